/* The paper's closed loop on a robot's terms, in plain C99: each controller
 * of a study file (e.g. studies/paper.yaml or the picked.yaml that `pick`
 * writes) runs 40 s against a tiny kinematic platform of this program's own,
 * through the C API of cleggtune/runtime.h, with the paper's disturbance
 * on the applied input over [15, 15.5) s, and the IAE of the run is
 * printed. The plant is not the simulator's (no platform dynamics, explicit
 * Euler): the numbers are not `cleggtune simulate`'s.
 *
 *   paper_loop STUDY [CONTROLLER...]
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cleggtune/runtime.h"

/* The kinematic platform: the point a ahead of the wheel axis at (x, y),
 * heading psi, following u and omega at once; the joints integrate their
 * rates. q: x, y, psi, theta1..3. */
static void advance(const double command[5], double ts, double a, double q[6]) {
  const double u = command[0], omega = command[1];
  int i;
  q[0] += ts * (u * cos(q[2]) - a * omega * sin(q[2]));
  q[1] += ts * (u * sin(q[2]) + a * omega * cos(q[2]));
  q[2] += ts * omega;
  for (i = 0; i < 3; ++i) q[3 + i] += ts * command[2 + i];
}

/* The end effector of the default geometry (l1 + lm = 0.6, l2 = l3 = 0.25,
 * b = 0.13; docs/model.md eqs. 1-3), for the IAE. */
static void end_effector(const double q[6], double h[3]) {
  const double r = 0.25 * cos(q[4]) + 0.25 * cos(q[4] + q[5]);
  h[0] = q[0] + 0.13 * cos(q[2]) + cos(q[3] + q[2]) * r;
  h[1] = q[1] + 0.13 * sin(q[2]) + sin(q[3] + q[2]) * r;
  h[2] = 0.6 + 0.25 * sin(q[4]) + 0.25 * sin(q[4] + q[5]);
}

static const double kDisturbance[5] = {0.3, 0.5, 0.3, -0.3, 0.3};

static int run(const char* study, const char* name) {
  char error[512];
  cleggtune_controller* c = cleggtune_controller_load(study, name, error, sizeof error);
  double q[6] = {0.0, 0.0, 0.0, 0.0, 0.7853981633974483, -1.5707963267948966};
  double ts, iae = 0.0, h_ref[3], v_ref[3], h[3], command[5];
  int k, n, i;
  if (!c) {
    fprintf(stderr, "paper_loop: %s\n", error);
    return 1;
  }
  ts = cleggtune_controller_sample_time(c);
  n = (int)floor(40.0 / ts + 0.5);
  for (k = 0; k < n; ++k) {
    double e2 = 0.0;
    cleggtune_controller_reference(c, k * ts, h_ref, v_ref);
    if (cleggtune_controller_step(c, q, h_ref, v_ref, command) != 0) {
      fprintf(stderr, "paper_loop: %s: step %d refused its input\n", name ? name : "(first)", k);
      cleggtune_controller_free(c);
      return 1;
    }
    end_effector(q, h);
    for (i = 0; i < 3; ++i) e2 += (h_ref[i] - h[i]) * (h_ref[i] - h[i]);
    iae += sqrt(e2) * ts;
    /* The paper's disturbance: added to the applied input on [15, 15.5) s. */
    if (k >= 1500 && k < 1550)
      for (i = 0; i < 5; ++i) command[i] += kDisturbance[i];
    advance(command, ts, 0.13, q);
  }
  printf("%s: IAE %.6g m s over %d samples\n", name ? name : "(first)", iae, n);
  cleggtune_controller_free(c);
  return 0;
}

int main(int argc, char** argv) {
  int i, failed = 0;
  if (argc < 2) {
    fprintf(stderr, "usage: paper_loop STUDY [CONTROLLER...]\n");
    return 2;
  }
  if (argc == 2) return run(argv[1], NULL);
  for (i = 2; i < argc; ++i) failed |= run(argv[1], argv[i]);
  return failed;
}
