# made by: palace_world thesis fig4_4 -o thesis_fig4_4.yaml
# Fig. 4.4 (§4.1.2): hovering at 10 m, cameras 30° from vertical, a 45 cm box ~12 m from the camera and a second box on the side
name: thesis_fig4_4
ground:
  size_m: [100, 100]
  texture_seed: 44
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
  - {center_ne_m: [0, 0], heading_deg: 0, size_m: [0.5, 0.5, 0.45], albedo: 0.7}
  - {center_ne_m: [-2, 5], heading_deg: 0, size_m: [0.4, 0.4, 0.3], albedo: 0.6}
ramps:
  []
low_texture:
  []
viewpoints:
  - {name: nominal, position_ned_m: [-7, 0, -10], attitude_deg: [0, 0, 0], camera_pitch_deg: -60}
