# The default parking lot (parking_lot.yaml) on photographic ground: a real aerial frame (OpenCV's
# aero1.jpg, read in place from ../shared/data/track/opencv_aero_pair/) tiled at 2 cm a pixel with mirrored
# repeats, for SLAD and stereo on real-looking ground (docs/simulator.md). Otherwise as parking_lot.yaml:
# two rows of 16 stalls, 30 cars, two empty stalls, the 5-45 cm test boxes of thesis §4.1.2 on the open
# ground, a ramp and a low-texture patch.
# Viewpoints: "nominal" hovers 12 m up between the south row and the boxes, heading west, cameras
# 30° from vertical (§4.1.3): cars on the right, the 25-45 cm boxes on the left, open asphalt
# between; "open_stalls" looks south at the two empty stalls of the north row.
# Frame: inertial NED, ground at D = 0; positions are (north, east) metres.
name: parking_lot_aero1
ground: {size_m: [240, 240], texture_seed: 7, albedo: 0.35, texture_m_per_px: 0.02,
         texture_image: ../../../shared/data/track/opencv_aero_pair/aero1.jpg}
lighting: {level: 0.9, sun_azimuth_deg: 135, sun_elevation_deg: 50}
lines:
  - {from_ne_m: [3.00, -21.60], to_ne_m: [8.50, -21.60], width_m: 0.12}
  - {from_ne_m: [3.00, -18.90], to_ne_m: [8.50, -18.90], width_m: 0.12}
  - {from_ne_m: [3.00, -16.20], to_ne_m: [8.50, -16.20], width_m: 0.12}
  - {from_ne_m: [3.00, -13.50], to_ne_m: [8.50, -13.50], width_m: 0.12}
  - {from_ne_m: [3.00, -10.80], to_ne_m: [8.50, -10.80], width_m: 0.12}
  - {from_ne_m: [3.00, -8.10], to_ne_m: [8.50, -8.10], width_m: 0.12}
  - {from_ne_m: [3.00, -5.40], to_ne_m: [8.50, -5.40], width_m: 0.12}
  - {from_ne_m: [3.00, -2.70], to_ne_m: [8.50, -2.70], width_m: 0.12}
  - {from_ne_m: [3.00, 0.00], to_ne_m: [8.50, 0.00], width_m: 0.12}
  - {from_ne_m: [3.00, 2.70], to_ne_m: [8.50, 2.70], width_m: 0.12}
  - {from_ne_m: [3.00, 5.40], to_ne_m: [8.50, 5.40], width_m: 0.12}
  - {from_ne_m: [3.00, 8.10], to_ne_m: [8.50, 8.10], width_m: 0.12}
  - {from_ne_m: [3.00, 10.80], to_ne_m: [8.50, 10.80], width_m: 0.12}
  - {from_ne_m: [3.00, 13.50], to_ne_m: [8.50, 13.50], width_m: 0.12}
  - {from_ne_m: [3.00, 16.20], to_ne_m: [8.50, 16.20], width_m: 0.12}
  - {from_ne_m: [3.00, 18.90], to_ne_m: [8.50, 18.90], width_m: 0.12}
  - {from_ne_m: [3.00, 21.60], to_ne_m: [8.50, 21.60], width_m: 0.12}
  - {from_ne_m: [-8.50, -21.60], to_ne_m: [-3.00, -21.60], width_m: 0.12}
  - {from_ne_m: [-8.50, -18.90], to_ne_m: [-3.00, -18.90], width_m: 0.12}
  - {from_ne_m: [-8.50, -16.20], to_ne_m: [-3.00, -16.20], width_m: 0.12}
  - {from_ne_m: [-8.50, -13.50], to_ne_m: [-3.00, -13.50], width_m: 0.12}
  - {from_ne_m: [-8.50, -10.80], to_ne_m: [-3.00, -10.80], width_m: 0.12}
  - {from_ne_m: [-8.50, -8.10], to_ne_m: [-3.00, -8.10], width_m: 0.12}
  - {from_ne_m: [-8.50, -5.40], to_ne_m: [-3.00, -5.40], width_m: 0.12}
  - {from_ne_m: [-8.50, -2.70], to_ne_m: [-3.00, -2.70], width_m: 0.12}
  - {from_ne_m: [-8.50, 0.00], to_ne_m: [-3.00, 0.00], width_m: 0.12}
  - {from_ne_m: [-8.50, 2.70], to_ne_m: [-3.00, 2.70], width_m: 0.12}
  - {from_ne_m: [-8.50, 5.40], to_ne_m: [-3.00, 5.40], width_m: 0.12}
  - {from_ne_m: [-8.50, 8.10], to_ne_m: [-3.00, 8.10], width_m: 0.12}
  - {from_ne_m: [-8.50, 10.80], to_ne_m: [-3.00, 10.80], width_m: 0.12}
  - {from_ne_m: [-8.50, 13.50], to_ne_m: [-3.00, 13.50], width_m: 0.12}
  - {from_ne_m: [-8.50, 16.20], to_ne_m: [-3.00, 16.20], width_m: 0.12}
  - {from_ne_m: [-8.50, 18.90], to_ne_m: [-3.00, 18.90], width_m: 0.12}
  - {from_ne_m: [-8.50, 21.60], to_ne_m: [-3.00, 21.60], width_m: 0.12}
curbs:
  - {from_ne_m: [14, -25], to_ne_m: [14, 25], width_m: 0.15, height_m: 0.15}
cars:
  - {center_ne_m: [5.75, -20.25], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.25}
  - {center_ne_m: [5.75, -17.55], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.60}
  - {center_ne_m: [5.75, -14.85], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.45}
  - {center_ne_m: [5.75, -12.15], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.30}
  - {center_ne_m: [5.75, -9.45], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.65}
  - {center_ne_m: [5.75, -1.35], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.70}
  - {center_ne_m: [5.75, 1.35], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.55}
  - {center_ne_m: [5.75, 4.05], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.40}
  - {center_ne_m: [5.75, 6.75], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.25}
  - {center_ne_m: [5.75, 9.45], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.60}
  - {center_ne_m: [5.75, 12.15], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.45}
  - {center_ne_m: [5.75, 14.85], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.30}
  - {center_ne_m: [5.75, 17.55], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.65}
  - {center_ne_m: [5.75, 20.25], heading_deg: 0, size_m: [4.5, 1.8, 1.45], albedo: 0.50}
  - {center_ne_m: [-5.75, -20.25], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.40}
  - {center_ne_m: [-5.75, -17.55], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.25}
  - {center_ne_m: [-5.75, -14.85], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.60}
  - {center_ne_m: [-5.75, -12.15], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.45}
  - {center_ne_m: [-5.75, -9.45], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.30}
  - {center_ne_m: [-5.75, -6.75], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.65}
  - {center_ne_m: [-5.75, -4.05], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.50}
  - {center_ne_m: [-5.75, -1.35], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.35}
  - {center_ne_m: [-5.75, 1.35], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.70}
  - {center_ne_m: [-5.75, 4.05], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.55}
  - {center_ne_m: [-5.75, 9.45], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.25}
  - {center_ne_m: [-5.75, 12.15], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.60}
  - {center_ne_m: [-5.75, 14.85], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.45}
  - {center_ne_m: [-5.75, 17.55], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.30}
  - {center_ne_m: [-5.75, 20.25], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.65}
  - {center_ne_m: [-5.75, 6.75], heading_deg: 180, size_m: [4.5, 1.8, 1.45], albedo: 0.45}
boxes:
  - {center_ne_m: [-20, -10], size_m: [0.05, 0.05, 0.05]}
  - {center_ne_m: [-20, -6], size_m: [0.10, 0.10, 0.10]}
  - {center_ne_m: [-20, -2], size_m: [0.15, 0.15, 0.15]}
  - {center_ne_m: [-20, 2], size_m: [0.25, 0.25, 0.25]}
  - {center_ne_m: [-20, 6], size_m: [0.35, 0.35, 0.35]}
  - {center_ne_m: [-20, 10], size_m: [0.45, 0.45, 0.45]}
ramps:
  - {center_ne_m: [25, 10], heading_deg: 90, size_m: [8, 4], slope_deg: 10}
low_texture:
  - {center_ne_m: [25, -10], size_m: [6, 6], albedo: 0.7}
viewpoints:
  - {name: nominal, position_ned_m: [-13, 16, -12], attitude_deg: [0, 0, -90], camera_pitch_deg: -60}
  - {name: open_stalls, position_ned_m: [12.678, -5.4, -12], attitude_deg: [0, 0, 180], camera_pitch_deg: -60}
