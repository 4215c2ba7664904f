// Every palace LCM type (lcmtypes/palace/*.lcm), in the order the fuzz targets' first byte
// selects them (lcm_messages_fuzz.cpp, fuzz_seeds.cpp): X(type) for each. A new type is added
// at the end, so that existing corpus files keep their meaning.
#pragma once

#include "palace/autonomy_level_t.hpp"
#include "palace/camera_control_t.hpp"
#include "palace/dynamic_state_t.hpp"
#include "palace/gps_fix_t.hpp"
#include "palace/heading_fuzzy_t.hpp"
#include "palace/landing_request_t.hpp"
#include "palace/laser_range_t.hpp"
#include "palace/mission_command_t.hpp"
#include "palace/mission_status_t.hpp"
#include "palace/mission_waypoints_t.hpp"
#include "palace/nav_source_t.hpp"
#include "palace/position_estimate_t.hpp"
#include "palace/sim_client_t.hpp"
#include "palace/sim_step_ack_t.hpp"
#include "palace/sim_step_t.hpp"
#include "palace/skid_switches_t.hpp"
#include "palace/slad_result_t.hpp"
#include "palace/sonar_range_t.hpp"
#include "palace/stereo_image_pair_t.hpp"
#include "palace/tracker_status_t.hpp"
#include "palace/vehicle_command_t.hpp"
#include "palace/vehicle_heading_t.hpp"
#include "palace/vehicle_status_t.hpp"
#include "palace/vehicle_waypoint_t.hpp"
#include "palace/waypoint_achieved_t.hpp"
#include "palace/waypoint_t.hpp"

#define PALACE_FUZZ_LCM_TYPES(X) \
  X(autonomy_level_t)            \
  X(camera_control_t)            \
  X(dynamic_state_t)             \
  X(gps_fix_t)                   \
  X(heading_fuzzy_t)             \
  X(landing_request_t)           \
  X(laser_range_t)               \
  X(mission_command_t)           \
  X(mission_status_t)            \
  X(mission_waypoints_t)         \
  X(nav_source_t)                \
  X(position_estimate_t)         \
  X(sim_client_t)                \
  X(sim_step_ack_t)              \
  X(sim_step_t)                  \
  X(skid_switches_t)             \
  X(slad_result_t)               \
  X(sonar_range_t)               \
  X(stereo_image_pair_t)         \
  X(tracker_status_t)            \
  X(vehicle_command_t)           \
  X(vehicle_heading_t)           \
  X(vehicle_status_t)            \
  X(vehicle_waypoint_t)          \
  X(waypoint_achieved_t)         \
  X(waypoint_t)
