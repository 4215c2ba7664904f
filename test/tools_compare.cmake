# palace's stereo calibration against OpenCV's on the 13 real chessboard pairs of
# shared/data/calib (OpenCV's samples): RMS, left focal length and baseline targets.
add_test(NAME calib.opencv_comparison
  COMMAND $<TARGET_FILE:palace_calib_compare> --board chess:9x6:0.025
          --left "${PALACE_SHARED_DATA_DIR}/calib/left*.jpg"
          --right "${PALACE_SHARED_DATA_DIR}/calib/right*.jpg"
          --check --json ${CMAKE_CURRENT_BINARY_DIR}/calib_compare.json)
set_tests_properties(calib.opencv_comparison PROPERTIES LABELS "regression;shared-data" TIMEOUT 600)
