# UBX codec and `dgkit ubx` (docs/ubx.md).
dgkit_add_test(NAME ubx_framer_test SOURCES ubx/ubx_framer_test.cpp LIBS dgkit::common LABELS unit)
dgkit_add_test(NAME ubx_messages_test SOURCES ubx/ubx_messages_test.cpp LIBS dgkit::common
               LABELS unit)
dgkit_add_test(NAME ubx_realdata_test SOURCES ubx/ubx_realdata_test.cpp LIBS dgkit::common
               LABELS realdata)
# Runs the built dgkit binary (not in a payload-only build, DGKIT_PAYLOAD_ONLY).
if(TARGET dgkit)
  dgkit_add_test(NAME ubx_cli_test SOURCES ubx/ubx_cli_test.cpp LIBS nlohmann_json::nlohmann_json
                 LABELS integration)
  add_dependencies(ubx_cli_test dgkit)
endif()
