/* The installed runtime from a consumer project: a controller from the
 * plain-C parameters, a few samples, the refusals. */
#include <math.h>
#include <stdio.h>

#include "cleggtune/runtime.h"

int main(void) {
  cleggtune_controller_params p;
  cleggtune_controller* c;
  char error[256];
  const double q[6] = {0.0, 0.0, 0.0, 0.0, 0.7853981633974483, -1.5707963267948966};
  const double nan_q[6] = {0.0, 0.0, NAN, 0.0, 0.7853981633974483, -1.5707963267948966};
  double h[3], v[3], command[5];
  int k;
  cleggtune_controller_params_init(&p);
  p.reference_start[0] = 0.4835533905932738;
  p.reference_start[2] = 0.6;
  c = cleggtune_controller_create(&p, error, sizeof error);
  if (!c) {
    printf("create failed: %s\n", error);
    return 1;
  }
  for (k = 0; k < 100; ++k) {
    cleggtune_controller_reference(c, k * cleggtune_controller_sample_time(c), h, v);
    if (cleggtune_controller_step(c, q, h, v, command) != CLEGGTUNE_OK) return 1;
    if (!(fabs(command[0]) < 100.0)) return 1;
  }
  if (cleggtune_controller_step(c, nan_q, h, v, command) != CLEGGTUNE_NON_FINITE_INPUT) return 1;
  for (k = 0; k < 5; ++k)
    if (command[k] != 0.0) return 1;
  cleggtune_controller_reset(c);
  cleggtune_controller_free(c);
  p.type = "no_such_type";
  if (cleggtune_controller_create(&p, error, sizeof error) != NULL) return 1;
  printf("runtime ok (%s)\n", error);
  return 0;
}
