# Open ground on photographic texture: a real aerial frame (OpenCV's aero3.jpg, read in place from
# ../shared/data/track/opencv_aero_pair/) tiled at 2 cm a pixel with mirrored repeats, and six test
# boxes of 0.3-0.5 m, for SLAD on real-looking ground (issue 24; docs/slad.md). Viewpoint "nominal"
# hovers 12 m up looking north, cameras 30° from vertical (§4.1.3): the boxes to the left of the
# view's centre, open ground to the right.
# Frame: inertial NED, ground at D = 0; positions are (north, east) metres.
name: open_ground_aero3
ground: {size_m: [120, 120], texture_seed: 3, albedo: 0.35, texture_m_per_px: 0.02,
         texture_image: ../../../shared/data/track/opencv_aero_pair/aero3.jpg}
lighting: {level: 0.9, sun_azimuth_deg: 135, sun_elevation_deg: 50}
boxes:
  - {center_ne_m: [4, -3.5], heading_deg: 0, size_m: [0.3, 0.3, 0.3], albedo: 0.55}
  - {center_ne_m: [7, -4.0], heading_deg: 20, size_m: [0.4, 0.4, 0.3], albedo: 0.6}
  - {center_ne_m: [10, -3.0], heading_deg: 45, size_m: [0.5, 0.5, 0.4], albedo: 0.5}
  - {center_ne_m: [5.5, -6.5], heading_deg: 10, size_m: [0.3, 0.3, 0.5], albedo: 0.65}
  - {center_ne_m: [8.5, -7.0], heading_deg: 0, size_m: [0.5, 0.3, 0.3], albedo: 0.45}
  - {center_ne_m: [12, -5.5], heading_deg: 30, size_m: [0.4, 0.4, 0.4], albedo: 0.6}
viewpoints:
  - {name: nominal, position_ned_m: [0, 0, -12], attitude_deg: [0, 0, 0], camera_pitch_deg: -60}
