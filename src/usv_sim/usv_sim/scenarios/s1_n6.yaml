name: s1_n6
description: >
  Scenario S1 of the paper (Section 4.1 and Appendix): n = 6, t_r = 6 s, v_max = 7 m/s, up the main channel of the Port of Los Angeles while an erratic 8 m/s vessel comes down it on a collision course and turns across the team on detection.
map: la_harbor.yaml
start: [1961.0, 2490.0]
goal: [1664.0, 3859.0]
planner: {safety_distance_m: 72.0, max_spacing_m: 100.0}
method: eaw
dt_s: 0.1
duration_s: 500.0
seed: 0
team:
  n: 6
  leader: 1
  t_r_s: 6.0
  v_max_mps: 7.0
  d_ij_m: 35.0
  formation: wedge
obstacles:
  - id: 1
    start: [1620.0, 3840.0]
    goal: [1950.0, 2330.0]
    speed_mps: 8.0
    max_turn_rate_radps: 1.4
    behavior: erratic
    turn_rad: 0.8
    hold_s: 16.0
    trigger_range_m: 130.0
    region: {center: [1620.0, 3840.0], semi_axes_m: [40.0, 120.0], angle_rad: -0.21}
    family:
      behaviors: [erratic, swerve, zigzag]
      trigger_range_m: [110.0, 170.0]
      turn_rad: [0.5, 1.2]
      turn_direction: either
      hold_s: [4.0, 16.0]
      lane_offset_m: [-25.0, 25.0]
