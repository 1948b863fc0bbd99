# End-to-end tests of the `isd` command line: each program runs the built `isd` (ISD_BINARY) the
# way users' scripts do and checks exit statuses, streams, JSON keys and the files left behind.
function(isd_cli_test target source)
  set(label integration)
  if(target MATCHES "_browser$")
    set(label browser)  # needs Chromium; excluded from the sanitizer run
  endif()
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main isd_warnings ${ARGN})
  target_compile_definitions(${target} PRIVATE ISD_BINARY="$<TARGET_FILE:isd>"
                                               ISD_NETWORKS_DIR="${PROJECT_SOURCE_DIR}/networks")
  add_dependencies(${target} isd)
  gtest_discover_tests(${target} PROPERTIES LABELS "${label}" DISCOVERY_TIMEOUT 60)
endfunction()

# The contract (docs/contract.md): exit statuses, stdout vs stderr, JSON keys, error locations.
isd_cli_test(cli_test_contract test_contract.cpp PkgConfig::GINAC)
# `isd codegen -o DIR` builds on its own.
isd_cli_test(cli_test_codegen_standalone test_codegen_standalone.cpp)
# What `isd` promises about the files it writes and about Ctrl-C (docs/files.md).
isd_cli_test(cli_test_files test_files.cpp)
# Bad input refused where it is read (#12 item 10, #13).
isd_cli_test(cli_test_input_validation test_input_validation.cpp)
# The white-velocity road (--f0 0, --kappa) and the literature's quarter car (docs/road.md, docs/literature.md).
isd_cli_test(cli_test_h2_road test_h2_road_cli.cpp)
# Refused numbers (null + notes), the linearisation note, the RK4 step refusal (#13).
isd_cli_test(cli_test_numeric_trust test_numeric_trust.cpp)
# Design problems as data (#14): --objective, --constraint, baseline, the seat example, JSON keys.
isd_cli_test(cli_test_problem test_problem.cpp)
# Optima with known answers reached at the default settings of `isd optimize` (#32): Warburton's
# TMD, a tuned inerter damper, the literature's strut, the half car, against closed forms and
# references written in the test. One model cache in the build tree serves all its tests (each
# runs in its own process).
isd_cli_test(cli_test_known_optima test_known_optima_cli.cpp Eigen3::Eigen isd_loader isd_sim)
target_compile_definitions(cli_test_known_optima PRIVATE
                           ISD_KNOWN_OPTIMA_CACHE="${CMAKE_CURRENT_BINARY_DIR}/known-optima-cache")
# `isd draw`: structure of every shipped network's SVG; the browser test decodes them in Chromium.
isd_cli_test(cli_test_draw test_draw.cpp)
isd_cli_test(cli_test_draw_browser test_draw_browser.cpp)
# `isd report NET`: the page for one network, opened in Chromium.
isd_cli_test(cli_test_report_browser test_report_browser.cpp)
# The lever (#15): the shipped rocker quarter car against the strut at the wheel scaled by n².
isd_cli_test(cli_test_lever test_lever_cli.cpp)
# `isd modes` and `isd derive --numeric` (#20) against closed forms.
isd_cli_test(cli_test_linear test_linear_cli.cpp isd_support)
# `isd cache list|clean` (#20): only what isd wrote is removed.
isd_cli_test(cli_test_cache test_cache_cli.cpp isd_support)
# Rigid bodies (#16): Iy = m·a·b against two point masses, the symmetric half car, a roll body.
isd_cli_test(cli_test_bodies test_bodies_cli.cpp)
# Admittance elements (#15): networks/qc_admittance.isd against series_isd through rms, freq, derive
# and the refinement (the C++ loader and optimiser, from the same start).
isd_cli_test(cli_test_admittance test_admittance_cli.cpp isd_loader isd_optim)
# Composable one-ports: port, use, slot and --fill (docs/network-format.md "Composing networks").
isd_cli_test(cli_test_compose test_compose.cpp PkgConfig::GINAC)
# `isd pr-check` and `isd synthesize` (#17): known answers, round trips through derive, refusals.
isd_cli_test(cli_test_synthesis test_synthesis_cli.cpp)
# Composable networks (#15) in every subcommand: a lever part, a filled slot, an admittance part.
isd_cli_test(cli_test_composable test_composable.cpp)
# Several inputs (#16): two roads on one track with a delay, through rms, freq, simulate, optimize.
isd_cli_test(cli_test_inputs test_inputs_cli.cpp)
target_compile_definitions(cli_test_inputs PRIVATE ISD_TEST_NETWORKS_DIR="${PROJECT_SOURCE_DIR}/tests/networks")
# `isd enumerate` (#18): closed form, hand layouts, threads, --out, refusals (docs/search.md).
isd_cli_test(cli_test_enumerate test_enumerate_cli.cpp)
# `isd optimize --slot NAME --class C` (#18): realisation, layouts, refusals (docs/search.md).
isd_cli_test(cli_test_optimize_class test_optimize_class_cli.cpp PkgConfig::GINAC)
# The structure search in `isd synthesize` (#17): fewer elements than the exact methods, floating
# values said, the budget's refusal, 100 random biquadratics through `isd derive`.
isd_cli_test(cli_test_synthesis_search test_synthesis_search_cli.cpp PkgConfig::GINAC)
# The shipped half and full car (#16): covariance against simulation, the wheelbase filter, optimize.
isd_cli_test(cli_test_vehicles test_vehicles_cli.cpp isd_support)
# Scale-out (#19, docs/scale-out.md): mpirun -n 1/2/3 against one process for enumerate, a grid sweep
# and a multi-start optimize; a checkpoint resumed after a kill; a mismatched checkpoint refused.
# Without MPI at configure time the mpirun cases skip (the one-process cases still run).
isd_cli_test(cli_test_scale_out test_scale_out_cli.cpp)
target_compile_definitions(cli_test_scale_out PRIVATE ISD_MPIEXEC="${ISD_MPIEXEC}")
# Issue #20's user tools: freq --psd against the covariance, units, isd report, isd bench, --help examples.
isd_cli_test(cli_test_usertools test_usertools_cli.cpp)
target_compile_definitions(cli_test_usertools PRIVATE ISD_TEST_NETWORKS_DIR="${PROJECT_SOURCE_DIR}/tests/networks")
# One realisation whatever the door (#29): realise::synthesize() against `isd synthesize --json`.
isd_cli_test(cli_test_realisation_doors test_realisation_doors.cpp isd_realise isd_synth)
# Reliability and security III (#28): checkpoints over every input and validated line by line,
# full stdout and disks, codegen as one unit, no cache directory, leftovers, long names, symlinks.
isd_cli_test(cli_test_reliability test_reliability_cli.cpp)
# `isd hinf` and hinf() in design problems (#31): the tuned mass damper against an independent scan.
isd_cli_test(cli_test_hinf test_hinf_cli.cpp)
target_compile_definitions(cli_test_hinf PRIVATE ISD_TEST_NETWORKS_DIR="${PROJECT_SOURCE_DIR}/tests/networks")
# `isd optimize -o FILE.isd`: the optimum written back as a network file (#34).
isd_cli_test(cli_test_optimum_file test_optimum_file_cli.cpp)
# Signal inputs (issue #30): the networks of examples/inputs.
isd_cli_test(cli_test_signals test_signals_cli.cpp)
target_compile_definitions(cli_test_signals PRIVATE ISD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Weighted outputs (#31): the comfort example of examples/comfort.
isd_cli_test(cli_test_weights test_weights_cli.cpp)
target_compile_definitions(cli_test_weights PRIVATE ISD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# peak(), vdv(), mean_square() in design problems (#31): against `isd simulate`, the refusals.
isd_cli_test(cli_test_time_domain test_time_domain_cli.cpp)
target_compile_definitions(cli_test_time_domain PRIVATE ISD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
