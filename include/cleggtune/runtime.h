/* The controller runtime's C API (docs/runtime.md): a tuned law on a robot,
 * from C, C++, Python ctypes, a ros2_control plugin or a MATLAB MEX.
 *
 * The law is the code the simulator runs (the closed loop of `simulate`,
 * `tune` and the analyses calls the same step), so a study's commands are
 * reproduced to the last bit from the same measured q and reference.
 *
 * Real-time safety: cleggtune_controller_step, _step_error, _reference,
 * _reset and _sample_time allocate nothing, throw nothing, take no lock and
 * do no I/O; their time is bounded (the pseudoinverse's eigenvalue iteration
 * is capped). Loading and creating allocate, once. A controller is used by
 * one thread at a time; distinct controllers are independent.
 *
 * Units: SI (m, s, rad); q, h_ref, v_ref in the world frame of the study
 * (docs/model.md). Plain C99; every function is callable from C++. */
#ifndef CLEGGTUNE_RUNTIME_H_
#define CLEGGTUNE_RUNTIME_H_

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cleggtune_controller cleggtune_controller;

/* From a study file (e.g. the picked.yaml that `pick` writes) and one of its controllers (NULL: the first).
   Returns NULL and writes a message into error on failure. Not real-time. */
cleggtune_controller* cleggtune_controller_load(const char* study_path, const char* controller_name,
                                                char* error, size_t error_size);
/* One control sample. q: x, y, psi, theta1, theta2, theta3 as measured. h_ref, v_ref: the end-effector
   reference position and velocity at this sample. command: u, omega, theta1_dot, theta2_dot, theta3_dot.
   Returns 0, or a negative code for non-finite input (command then holds zeros). Real-time safe. */
int cleggtune_controller_step(cleggtune_controller* c, const double q[6], const double h_ref[3],
                              const double v_ref[3], double command[5]);
/* The study's reference at time t since the start of the task. */
void cleggtune_controller_reference(const cleggtune_controller* c, double t, double h_ref[3], double v_ref[3]);
void cleggtune_controller_reset(cleggtune_controller* c);   /* integrals, reset filter, history */
double cleggtune_controller_sample_time(const cleggtune_controller* c);
void cleggtune_controller_free(cleggtune_controller* c);

/* ---- extensions ------------------------------------------------------- */

/* Return codes of the step functions. */
#define CLEGGTUNE_OK 0
#define CLEGGTUNE_NON_FINITE_INPUT (-1)  /* a NaN or an infinity in q, h_ref, v_ref (or e): nothing advanced */
#define CLEGGTUNE_NON_FINITE_OUTPUT (-2) /* the law's command was not finite (it advanced) */
#define CLEGGTUNE_NULL_ARGUMENT (-3)     /* c or an array is NULL */

/* One control sample on a measured tracking error e = h_ref - h_measured (an end-effector position
   measured by other means than the joint angles, e.g. motion capture); J is still formed from q.
   cleggtune_controller_step is this with e = h_ref - h_ee(q). The simulator's measurement noise
   (noise.position_std) is noise on e: its logs replay through this function. Real-time safe. */
int cleggtune_controller_step_error(cleggtune_controller* c, const double q[6], const double e[3],
                                    const double v_ref[3], double command[5]);

/* Everything a law needs, for a target without a YAML reader (a microcontroller, a MEX file).
   cleggtune_controller_params_init fills in the paper's SMC+Clegg and the default study; set what
   differs. A key the type does not use is ignored. */
typedef struct cleggtune_controller_params {
  const char* type; /* smc | smc_clegg | smc_reset | sta | sta_reset */
  /* gains (docs/controllers.md) */
  double lambda1;   /* 1/s */
  double k_d;       /* m/s */
  double delta;     /* m */
  double k_cl;      /* reset proportion in [0, 1] */
  double pole;      /* 1/s, reset element pole (smc_reset, sta_reset) */
  double gamma;     /* reset value factor in [-1, 1] (smc_reset, sta_reset) */
  double k1;        /* m^1/2/s (sta, sta_reset) */
  double k2;        /* m/s^2 (sta, sta_reset) */
  int reset_filter_window; /* samples of the error derivative's moving average */
  double sigma_min; /* below this singular value of J: the damped pseudoinverse */
  double damping;   /* m, mu of the damped pseudoinverse */
  double reset_dwell;    /* s, least time between two resets of one axis (0: none) */
  double reset_deadband; /* m/s, hysteresis on the filtered error derivative (0: none) */
  double sample_time; /* s */
  /* the manipulator's geometry (m): links l1..l3, arm base height lm, point a, arm offset b */
  double l1, l2, l3, lm, a, b;
  /* per-input saturation of the command (symmetric, > 0) when has_limits != 0 */
  int has_limits;
  double limits[5];
  /* limits in the robot's units (0: none): wheel speed (rad/s) with the wheel radius and the track
     width (m), (u, omega) scaled together; joint velocities (rad/s), each clipped */
  double wheel_speed_limit, wheel_radius, track_width;
  double joint_velocity_limit[3];
  /* the reference: the inclined square (side m, tilt deg, s per edge) from reference_start (m), or,
     when points != NULL, point_count waypoints of 4 numbers t (s), x, y, z (m) (row after row),
     joined by interpolation 0 (pchip), 1 (linear) or 2 (cubic); copied at create */
  double side, tilt_deg, edge_time;
  double reference_start[3];
  const double* points;
  size_t point_count;
  int interpolation;
} cleggtune_controller_params;

void cleggtune_controller_params_init(cleggtune_controller_params* p);
/* Returns NULL and writes a message into error when a value is invalid. Not real-time. */
cleggtune_controller* cleggtune_controller_create(const cleggtune_controller_params* p, char* error,
                                                  size_t error_size);

#ifdef __cplusplus
}
#endif

#endif /* CLEGGTUNE_RUNTIME_H_ */
