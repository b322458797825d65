# The paper's experiments (scripts/paper/*.lua, Sec. IV of the paper): each is a CTest test
# script.paper.<name> (named like every other script; tests/engine/scenario/ leaves these to this
# file) that runs `rvs run FILE` with the script's own perception (the camera) and seed; exit 0 =
# the paper's bounds hold. Label `paper;scenario`. Each also runs as script.paper-preset.<name> with
# the paper's controller as published (label `paper;paper-preset`). A script whose header carries an
# `-- @known-failing:` line (rvs does not meet that paper bound: a finding, written in the header
# with the measured value) is labelled `paper;paper-known-failing` instead, so that the `scenario`
# label stays green; tools/test leaves that label out unless given -L/-LE of its own.
# tools/report/rvs_report.py runs the same scripts and writes report.md.
file(GLOB rvs_paper_scripts CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scripts/paper/*.lua)
foreach(script ${rvs_paper_scripts})
  get_filename_component(stem ${script} NAME_WE)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${script})  # the label follows the header
  file(STRINGS ${script} known_failing REGEX "^--[ \t]*@known-failing")
  if(known_failing)
    set(labels "paper;paper-known-failing")
  else()
    set(labels "paper;scenario")
  endif()
  add_test(NAME script.paper.${stem}
    COMMAND rvs run ${script} --out ${CMAKE_BINARY_DIR}/scenario_runs/paper.${stem} --no-video
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(script.paper.${stem} PROPERTIES LABELS "${labels}" TIMEOUT 300)
  # The same experiment flown by the paper's controller as published (controller{ preset = "paper" }):
  # label `paper-preset`, which tools/test leaves out by default — where it fails, the failure is
  # the finding (report.md shows both presets side by side).
  add_test(NAME script.paper-preset.${stem}
    COMMAND rvs run ${script} --set controller.preset=paper --out ${CMAKE_BINARY_DIR}/scenario_runs/paper-preset.${stem} --no-video
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(script.paper-preset.${stem} PROPERTIES LABELS "paper;paper-preset" TIMEOUT 300)
endforeach()

# The iMPC reaches the goal sooner than the IBVS baseline (both runs are fixtures).
set_tests_properties(script.paper.compare_impc script.paper.compare_ibvs PROPERTIES FIXTURES_SETUP paper_compare_runs)
add_test(NAME paper.ibvs_slower_than_impc
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/compare_controllers.py
          ${CMAKE_BINARY_DIR}/scenario_runs/paper.compare_impc/summary.json
          ${CMAKE_BINARY_DIR}/scenario_runs/paper.compare_ibvs/summary.json)
set_tests_properties(paper.ibvs_slower_than_impc PROPERTIES LABELS "paper;scenario" FIXTURES_REQUIRED paper_compare_runs TIMEOUT 30)

# tools/report/rvs_report.py on a synthetic run folder and a stand-in rvs (no simulation).
add_test(NAME report_test COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/report_test.py)
set_tests_properties(report_test PROPERTIES LABELS unit TIMEOUT 120)
