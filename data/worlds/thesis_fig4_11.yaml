# made by: palace_world thesis fig4_11 -o thesis_fig4_11.yaml
# Fig. 4.11 (§4.1.2): cameras straight down at a box from 10, 15, 20, 25 and 30 m
name: thesis_fig4_11
ground:
  size_m: [100, 100]
  texture_seed: 411
  albedo: 0.35
lighting:
  level: 0.8
  sun_azimuth_deg: 134.988856533
  sun_elevation_deg: 49.8473281764
lines:
  []
curbs:
  []
cars:
  []
boxes:
  - {center_ne_m: [0, 0], heading_deg: 0, size_m: [1, 1, 0.45], albedo: 0.7}
ramps:
  []
low_texture:
  []
viewpoints:
  - {name: alt_10m, position_ned_m: [0, 0, -10], attitude_deg: [0, 0, 0], camera_pitch_deg: -90}
  - {name: alt_15m, position_ned_m: [0, 0, -15], attitude_deg: [0, 0, 0], camera_pitch_deg: -90}
  - {name: alt_20m, position_ned_m: [0, 0, -20], attitude_deg: [0, 0, 0], camera_pitch_deg: -90}
  - {name: alt_25m, position_ned_m: [0, 0, -25], attitude_deg: [0, 0, 0], camera_pitch_deg: -90}
  - {name: alt_30m, position_ned_m: [0, 0, -30], attitude_deg: [0, 0, 0], camera_pitch_deg: -90}
