# Lua 5.4 scenario scripts (Debian's liblua5.4-dev, through our own thin binding of the C API).
pkg_check_modules(LUA REQUIRED IMPORTED_TARGET lua5.4)
target_sources(rvs_engine PRIVATE
  lua_sandbox.cpp
  scenario_script.cpp
)
target_link_libraries(rvs_engine PUBLIC PkgConfig::LUA)
