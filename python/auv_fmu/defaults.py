"""The settings the tools share, each defined once: the paper's case study (start values, command,
length, step), the fin limit, and the acceptance criteria a run is judged by (auv_fmu.metrics.judge_run).
The commands import them from here; no command imports another command's constants.
"""

import math

# Section 5 of the paper, set explicitly (they are also the FMUs' defaults): initial state
# v = 30 m/s, y_e = 0, omega_z1 = 0; command 50 m; NN 8-10-1 with zero weights; Gamma_ho = 5 I,
# Gamma_ih = 0.2 I, Gamma_k = 0.05; S = de/dt + 4 e; epsilon = 0.3. The rest (tau_ref, Gamma_w,
# Lambda, the k_hat bounds, the input scales) are the spec's choices, left at the FMU defaults.
Y_CMD = 50.0  # m: the case study's depth command
CASE_STUDY_PLANT = {"v_0": 30.0, "y_e_0": 0.0, "omega_z1_0": 0.0}
CASE_STUDY_CONTROLLER = {
    "y_cmd": Y_CMD,
    "hidden": 10,
    "Gamma_ho": 5.0,
    "Gamma_ih": 0.2,
    "Gamma_k": 0.05,
    "lambda": 4.0,
    "epsilon": 0.3,
}
STOP_TIME = 60.0  # s: the case study's length (case study, Monte Carlo, check)
DEFAULT_STEP = 0.01  # s: the communication step h
DEFAULT_DELTA_MAX = math.radians(30.0)  # rad: the controller's fin limit, when an FMU does not say
# the vehicles and the fin servo: parameter sets the plant FMU ships (resources/parameter-sets/<name>.json)
VEHICLES = {"forward": "forward-plane", "stern": "stern-plane"}
FIN_SERVO = "fin-servo"

# The acceptance criteria (the spec's)
SETTLE_WINDOW = (50.0, 60.0)  # s: the settling window of the 60 s case study, its last ...
SETTLE_SECONDS = 10.0  # ... 10 s; a run of another length, or a mission leg, is judged over its last 10 s
SETTLED_TOLERANCE = 0.1  # m: settled when max |y_e - y_cmd| over the settling window is at most this
SETTLING_BAND = 0.02  # of the command: the band of the settling time
RATE_AFTER = 10.0  # s: the fin command rate is taken from this time on
SMOOTH_REVERSALS_PER_S = 1.0  # smooth: at most this many sign reversals of delta_e per second ...
SMOOTH_RATE_DEG_S = 60.0  # ... and a fin command rate of at most this (deg/s)
# Under sensor noise the fin is judged by what a servo must follow (issue 16): the true depth within
# `settle` m over the window, the 99th percentile of the fin command rate after RATE_AFTER at most `p99`
# deg/s and the std of delta_e over the window at most `std` deg (None: no goal), per sensors set; a set
# given as a file is held to sensors-typical's goals.
SENSOR_GOALS = {
    "sensors-typical": {"settle": 0.10, "p99": 5.0, "std": 0.05},
    "sensors-noisy": {"settle": 0.15, "p99": 15.0, "std": None},
}
DEFAULT_SENSOR_GOALS = "sensors-typical"
