# Platform parameters B1..B6 (eq. 9, docs/model.md) identified by `cleggtune identify`
# from study 'identify_platform' on 2026-12-22 (cleggtune 0.1.0).
# Use it in a study with `plant: path/to/identified.yaml` (or {include: ..., key: value}).
usable: true
plant:
  B: [0.2603100647459039, 0.2507550010375415, -0.0005110327386593449, 0.9965472456756024, 0.0006719776477073509, 1.0778201434291335]
  input_delay: 0  # s, fixed (identification.input_delay)
identification:
  study: identify_platform
  std: [0.00033399444682783027, 0.00010736258802305135, 0.00024021311018400577, 0.00040612151472207964, 0.0022369683462137913, 0.0007201735843738704]
  # std of the u and omega residuals (m/s, rad/s; sigma_robust: 1.4826 MAD, outliers aside): the
  # odometry's velocity noise, for information; the closed loop's measurement noise is the study's
  # noise.position_std (docs/identification.md)
  measurement_noise: {u_std: 0.02782420120812934, omega_std: 0.05050943272150449, u_sigma_robust: 0.003314463848734206, omega_sigma_robust: 0.006882528311778288}
  # Covariance of B1..B6 (row i, column j: cov(Bi, Bj), SI units squared): the output-error fit's,
  # scaled by the residual variance. Rows and columns of fixed parameters (known exactly) and of
  # parameters that are not identifiable (the data say nothing about them) are zero.
  covariance:
    - [1.1155229051182833e-07, 1.118491718011595e-12, -9.51692235196634e-09, -1.4110097514122951e-08, -1.4674384896764242e-10, 4.293977777390127e-11]
    - [1.118491718011595e-12, 1.1526725307007447e-08, 1.2521561910059547e-13, 1.5906956600067212e-11, -2.2702635618663376e-08, 6.633481972190013e-09]
    - [-9.51692235196634e-09, 1.2521561910059547e-13, 5.770233830427329e-08, 8.286432361967641e-08, 4.053382712369965e-10, -1.925514423044097e-10]
    - [-1.4110097514122951e-08, 1.5906956600067212e-11, 8.286432361967641e-08, 1.6493468472015636e-07, 8.086335689248899e-10, -2.6787920720008767e-10]
    - [-1.4674384896764242e-10, -2.2702635618663376e-08, 4.053382712369965e-10, 8.086335689248899e-10, 5.004027381962464e-06, -1.504395607839387e-06]
    - [4.293977777390127e-11, 6.633481972190013e-09, -1.925514423044097e-10, -2.6787920720008767e-10, -1.504395607839387e-06, 5.186499916299082e-07]
  identifiable: [true, true, true, true, true, true]
  fit_percent: {u: 84.80742786835785, omega: 90.89360336778381}
  termination: CONVERGENCE
  logs:
    - data/platform.csv
