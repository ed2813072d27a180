# An annotated scenario: every key is optional and defaults to the paper's value (or the assumed
# vehicle of docs/design.md), so a file states only what differs. Fly it with
#   build/apps/supertwist run examples/lemniscate_effectiveness.yaml --out out/lemniscate
name: lemniscate_effectiveness     # used in summaries and folder names
description: "figure-eight, 15 % effectiveness loss 10-25 s, a weak motor 12-20 s, model mismatch"
seed: 7                            # the run's one random generator
duration: 40                       # [s]
rates: {physics: 1000, inner_loop: 1000, controller: 200, mocap: 120}   # [Hz]; controller and inner_loop divide physics
vehicle: {mass: 0.85, c_lift: 1.0} # the *true* plant (also: inertia, arm_length, motor_max_thrust,
                                   #   motor_time_constant, yaw_moment_coefficient, thrust_model_factor, gravity, c_drag)
model: {mass: 0.80}                # what the controller believes (defaults: the vehicle's values)
observer: {alpha: 1.30, beta: 0.825}          # or {f1_bar: 0.75} (Remark 1), not both
controller: stc-sto                # the paper (default); or stc-only, cascaded-pid, inertial-sto (baselines)
stc: {d1: [0.1, 0.1, 0.05], lambda: [4, 4, 4], lambda_omega: 1.0}  # STC gains; or k1/k2; also max_tilt_deg,
                                   #   min_vertical_accel, thrust_min, thrust_max [N], w_limit, max_body_rate_deg
thrust: {min: 0.02, max: 0.95}     # normalised limits; `hover` defaults to the vehicle's hover thrust
trajectory: {type: lemniscate, half_width: 1.5, period: 20, center: [0, 0, 1.5]}  # or circle / hover
initial: {position: [0, 0, 1.0]}   # default: the trajectory's start, at rest
fault: {type: effectiveness, shape: abrupt, magnitude: 0.15, start: 10, end: 25, ramp: 0.1}  # magnitude: Δk (0.15 = 15 %)
compensation: {on: 0, off: 30}     # (13a)'s compensation switched off at 30 s; `off: never` keeps it on
motor_faults: [{motor: 3, dk: 0.2, start: 12, end: 20}]   # beyond the paper: motor 3 (front left) loses 20 %
sensors: {position_noise: 0.001, attitude_noise_deg: 0.2, velocity_noise: 0.01, latency: 0.01, gyro_noise: 0.005}
phases: [[0, 10], [10, 25], [25, 30], [30, 40]]          # reporting intervals [s]
log: {decimation: 1}               # log every n-th controller step
