# Lua 5.4 scenario scripts (Debian's liblua5.4-dev, through our own thin binding of the C API).
pkg_check_modules(LUA REQUIRED IMPORTED_TARGET lua5.4)
target_sources(rvs_engine PRIVATE
  lua_sandbox.cpp
  scenario_script.cpp
  declarations.cpp
  scenario_keys.cpp
  scenario_print.cpp
  expect.cpp
  events.cpp
  queries_random.cpp
  overrides.cpp
  source_lines.cpp
)
target_link_libraries(rvs_engine PUBLIC PkgConfig::LUA)
if(RVS_FUZZ)
  # The sandbox's panic handler aborts under the fuzzer, so that libFuzzer keeps the input.
  set_source_files_properties(lua_sandbox.cpp DIRECTORY ${PROJECT_SOURCE_DIR}/engine PROPERTIES COMPILE_DEFINITIONS RVS_FUZZING)
endif()
