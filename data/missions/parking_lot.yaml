# The bundled mission over data/worlds/parking_lot.yaml (docs/mission.md): take off from the
# aisle at (0, 0), fly east along it and turn west over the boxes' side of the lot, and land
# near (-13, 9), the open asphalt between the south row of cars and the test boxes (the lot's
# "nominal" viewpoint looks at it from 12 m). Heights above the ground (D = 0).
waypoints:
  - {ne_m: [0, 0], height_m: 15}
  - {ne_m: [-13, 28], height_m: 15, yaw_deg: -90}
  - {ne_m: [-13, 9], height_m: 15, yaw_deg: -90, land: true}
rally: {ne_m: [0, 0], height_m: 20}
autonomy: full
approval_timeout_s: 30
landing: {survey_height_m: 12, search_radius_m: 100, glide_step_m: 6}
