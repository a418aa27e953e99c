# usv-tune spec: the EAW/AW gains the paper leaves open, for the four paper scenarios.
#   usv-tune config/tune/eaw_gains.yaml --candidates 30 --seed 0 --out out/tune/eaw_gains
parameters:                 # any field of GuidanceParams, or guard.<field of GuardParams>
  eta_2: {low: 0.01, high: 0.15, log: true}           # waypoint attraction, Eq. (6)
  eta_3: {low: 0.02, high: 0.2, log: true}            # moving-obstacle repulsion, Eq. (7)
  los_lookahead_m: {low: 30, high: 120}               # LOS lookahead Delta [m]
  delta_s_m: {low: 40, high: 150}                     # EAW prediction distance Delta s [m]
  z_points: {low: 3, high: 8}                         # EAW points Z
  prediction_reach: {low: 0.3, high: 1.0}
  heading_authority_mps2: {low: 0.05, high: 1.0, log: true}
train:                      # 4 scenarios x 2 methods x (nominal + 2 lambda + 2 family) = 40 runs
  scenarios: [s1_n3, s2_n3, s1_n6, s2_n6]
  methods: [aw, eaw]
  nominal: true
  trials: 2
  seed: 7000
  family_trials: 2
  family_seed: 8000
evaluate:                   # the same scenarios and methods, 8 + 8 draws never trained on
  trials: 8
  seed: 9000
  family_trials: 8
  family_seed: 9500
objectives: [worst_cross_track_m, mean_effort_rad]
constraints: {min_obstacle_distance_m: 20.0, min_inter_usv_distance_m: 10.0, all_at_goal: true}
