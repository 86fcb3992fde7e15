# ground/photo (docs/photo.md): camera model, conventions, files, resection, intersection, BA.
if(TARGET dgkit_photo)
  dgkit_add_test(NAME photo_model_test SOURCES photo/photo_model_test.cpp LIBS dgkit::photo
                 LABELS unit)
  dgkit_add_test(NAME photo_ba_test SOURCES photo/photo_ba_test.cpp LIBS dgkit::photo
                 LABELS unit)
  # DBAT's Strasbourg block (tests/photo/data/dbat_sxb, BSD-style licence) vs DBAT's report;
  # more variants with DGKIT_DBAT_DIR=<DBAT checkout> (must-show 5).
  dgkit_add_test(NAME photo_dbat_test SOURCES photo/photo_dbat_test.cpp LIBS dgkit::photo
                 LABELS unit)
endif()
if(TARGET dgkit_photo AND TARGET dgkit)
  # Runs the built dgkit binary.
  dgkit_add_test(NAME photo_cli_test SOURCES photo/photo_cli_test.cpp
                 LIBS dgkit::photo nlohmann_json::nlohmann_json LABELS integration)
  add_dependencies(photo_cli_test dgkit)
endif()
if(TARGET dgkit_photo AND TARGET dgsim_core)
  # dgsim's calibration flight (two seeds) through the bundle adjustment: must-shows 2 and 6
  # (14 s since the speed work of issue 12 must-show 8; was labelled slow).
  dgkit_add_test(NAME photo_dgsim_test SOURCES photo/photo_dgsim_test.cpp
                 LIBS dgkit::photo dgsim_core LABELS integration)
endif()
