# Tests run through PETSc's own test harness: gmakegentest.py turns the /*TEST ... TEST*/ blocks
# of tests/*.c into run scripts, and each script becomes one CTest test. The scripts exit 0 even
# when a diff fails, so harness-check.sh fails the test on any "not ok" line.

find_package(Python3 REQUIRED COMPONENTS Interpreter)
pkg_get_variable(PETSC_PREFIX PETSc prefix)
set(PETSC_CONFIG_DIR /usr/share/petsc/3.18/share/petsc/examples/config
    CACHE PATH "Folder of PETSc's gmakegentest.py (Debian package libpetsc3.18-dev-examples)")
if(NOT EXISTS ${PETSC_CONFIG_DIR}/gmakegentest.py)
  message(FATAL_ERROR "gmakegentest.py not found in ${PETSC_CONFIG_DIR}: install libpetsc3.18-dev-examples")
endif()

set(HARNESS_DIR ${CMAKE_BINARY_DIR}/harness)
set(HARNESS_EXEC_DIR ${HARNESS_DIR}/tests)
file(MAKE_DIRECTORY ${HARNESS_EXEC_DIR})

# Unit tests of pure functions link the same library as the application.
foreach(t test_kernel test_rheology test_bandilu)
  add_executable(${t} ${t}.c)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${t} PRIVATE icepic_core)
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${HARNESS_EXEC_DIR})
endforeach()
# The scripts of tests/icepic.c and tests/stability.c run the application from beside them.
add_custom_target(harness_link ALL
  COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:icepic> ${HARNESS_EXEC_DIR}/icepic
  COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:icepic> ${HARNESS_EXEC_DIR}/stability
  DEPENDS icepic)

# Generate the scripts now; re-run whenever a TEST block may have changed.
file(GLOB HARNESS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${HARNESS_SOURCES})
file(GLOB OLD_SCRIPTS ${HARNESS_EXEC_DIR}/run*.sh)
if(OLD_SCRIPTS)
  file(REMOVE ${OLD_SCRIPTS})
endif()
execute_process(
  COMMAND ${Python3_EXECUTABLE} ${PETSC_CONFIG_DIR}/gmakegentest.py --petsc-dir=${PETSC_PREFIX} --petsc-arch=
          --srcdir=${PROJECT_SOURCE_DIR} --pkg-pkgs=tests --testdir=${HARNESS_DIR}
  WORKING_DIRECTORY ${HARNESS_DIR}
  RESULT_VARIABLE gen_rc OUTPUT_VARIABLE gen_out ERROR_VARIABLE gen_out)
if(NOT gen_rc EQUAL 0)
  message(FATAL_ERROR "gmakegentest.py failed:\n${gen_out}")
endif()
if(gen_out MATCHES "not found")
  message(WARNING "Harness reference outputs missing:\n${gen_out}")
endif()

set(TEST_ENV "srcdir=${CMAKE_CURRENT_SOURCE_DIR}" "PYTHONPATH=${PROJECT_SOURCE_DIR}/tools" "OMPI_ALLOW_RUN_AS_ROOT=1" "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
             "OMPI_MCA_rmaps_base_oversubscribe=1")
file(GLOB HARNESS_SCRIPTS ${HARNESS_EXEC_DIR}/run*.sh)
foreach(script ${HARNESS_SCRIPTS})
  get_filename_component(name ${script} NAME_WE)
  string(REGEX REPLACE "^run" "" name ${name})
  add_test(NAME harness/${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/harness-check.sh ${script})
  set_tests_properties(harness/${name} PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 300)
endforeach()

# Bad input: clear message, non-zero exit and no hang on 1, 2 and 3 ranks.
add_test(NAME bad_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad-input.sh $<TARGET_FILE:icepic> ${PROJECT_SOURCE_DIR}/options/basin.opts)
set_tests_properties(bad_input PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600)
# The harness must notice a wrong reference output: run one script against a corrupted copy.
add_test(NAME harness_detects_broken_reference
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/harness-selftest.sh ${HARNESS_EXEC_DIR}/runtest_rheology_1.sh
                 ${CMAKE_CURRENT_SOURCE_DIR}/harness-check.sh)
set_tests_properties(harness_detects_broken_reference PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 120)

# `icepic -help` lists the stable options with their units.
add_test(NAME help_lists_options COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/help-lists-options.sh $<TARGET_FILE:icepic>)
set_tests_properties(help_lists_options PROPERTIES ENVIRONMENT "${TEST_ENV}")

# The output files follow the documented layout and agree with each other (needs Debian's h5py).
set(PYTHON_H5PY /usr/bin/python3 CACHE FILEPATH "A Python with numpy and h5py")
add_test(NAME output_run COMMAND mpiexec -n 2 $<TARGET_FILE:icepic> -options_file ${PROJECT_SOURCE_DIR}/options/basin.opts
                                 -ts_max_time 1800 -output_interval 600 -icepic_quiet -output_prefix ${CMAKE_CURRENT_BINARY_DIR}/output_check)
add_test(NAME output_layout COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-output.py ${CMAKE_CURRENT_BINARY_DIR}/output_check)
set_tests_properties(output_run PROPERTIES ENVIRONMENT "${TEST_ENV}" FIXTURES_SETUP output)
set_tests_properties(output_layout PROPERTIES FIXTURES_REQUIRED output ENVIRONMENT "${TEST_ENV}")

# The code follows the committed .clang-format.
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  file(GLOB FORMAT_SOURCES ${PROJECT_SOURCE_DIR}/src/*.[ch] ${PROJECT_SOURCE_DIR}/src/momentum/*.[ch] ${PROJECT_SOURCE_DIR}/include/*.h ${CMAKE_CURRENT_SOURCE_DIR}/*.[ch] ${PROJECT_SOURCE_DIR}/tools/*.c)
  add_test(NAME clang_format COMMAND ${CLANG_FORMAT} --dry-run -Werror ${FORMAT_SOURCES})
endif()

# PIC core: partition of unity, rank independence, a full solid-body turn against upwind, CICE's slotted cylinder, the
# SPH density at rest and under compression, and the particles at an ice edge.
foreach(c unity ranks rotation open boxslotcyl sph_rest sph_guard edge_pile)
  add_test(NAME pic_${c} COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-pic.py $<TARGET_FILE:icepic> ${PROJECT_SOURCE_DIR}/options
                                 ${CMAKE_CURRENT_BINARY_DIR}/pic_${c} ${c})
  set_tests_properties(pic_${c} PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600)
endforeach()

# Momentum solver against analytic solutions, and the failure path.
foreach(c freedrift inertial split inner retry tests bounds mms jacobian primaldual storage multigrid blocks mevp guess carry)
  add_test(NAME momentum_${c} COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-momentum.py $<TARGET_FILE:icepic>
                                      ${CMAKE_CURRENT_BINARY_DIR}/momentum_${c} ${c})
  set_tests_properties(momentum_${c} PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600)
endforeach()

# Land masks: coasts hold the ice and its momentum like walls.
# Output that never claims a success it did not have: typos and -help, a full disk, SIGKILL, a failed check.
add_test(NAME output_honest COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-output-honest.py $<TARGET_FILE:icepic>
                                    ${CMAKE_CURRENT_BINARY_DIR}/output_honest)
set_tests_properties(output_honest PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600)
# Two runs never write one output prefix at once (<prefix>.lock).
add_test(NAME prefix_lock COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-prefix-lock.py $<TARGET_FILE:icepic>
                                  ${CMAKE_CURRENT_BINARY_DIR}/prefix_lock)
set_tests_properties(prefix_lock PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 300)
# Solver files of options/solvers/ laid over the physics-only scenes.
add_test(NAME solver_files COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-solvers.py $<TARGET_FILE:icepic>
                                   ${CMAKE_CURRENT_BINARY_DIR}/solver_files)
set_tests_properties(solver_files PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 900)
# tools/icepic_read.py, the Python reader of the output, against the file it reads
add_test(NAME reader COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-reader.py $<TARGET_FILE:icepic>
                             ${CMAKE_CURRENT_BINARY_DIR}/reader)
set_tests_properties(reader PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 300)
# The output through xarray and ncdump (netCDF-4 dimensions, CF attributes), 1 and 2 ranks
add_test(NAME output_cf COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-cf-output.py $<TARGET_FILE:icepic>
                                ${CMAKE_CURRENT_BINARY_DIR}/output_cf)
set_tests_properties(output_cf PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 300)
# Gridded forcing from netCDF files written by netCDF4-python: the faces against analytic fields, 1 and 2 ranks, refusals
add_test(NAME forcing_files COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-forcing-files.py $<TARGET_FILE:icepic>
                                    ${CMAKE_CURRENT_BINARY_DIR}/forcing_files)
set_tests_properties(forcing_files PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600)
# The snow of the initial ice file carried by the particles: against the uniform load, conserved, restart, refusals
add_test(NAME snow_field COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-snow-field.py $<TARGET_FILE:icepic>
                                 ${CMAKE_CURRENT_BINARY_DIR}/snow_field)
set_tests_properties(snow_field PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 300)
# Every TS and SNES type of PETSc 3.18 runs or is refused at set-up naming why; a user's error in a few lines
add_test(NAME solver_types COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-solver-types.py $<TARGET_FILE:icepic>
                                   ${CMAKE_CURRENT_BINARY_DIR}/solver_types)
set_tests_properties(solver_types PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 900)
# Small inputs once accepted silently: refused naming the option, or said in a note; the reader as a program
add_test(NAME input_notes COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-input-notes.py $<TARGET_FILE:icepic>
                                  ${CMAKE_CURRENT_BINARY_DIR}/input_notes)
set_tests_properties(input_notes PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 300)
# The XDMF index through VTK's XDMF reader (ParaView's), with VTK from PyPI in a venv; skipped (77) where it cannot be installed
add_test(NAME xdmf_vtk COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-xdmf-vtk.py $<TARGET_FILE:icepic>
                               ${CMAKE_CURRENT_BINARY_DIR}/xdmf_vtk)
set_tests_properties(xdmf_vtk PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600 SKIP_RETURN_CODE 77)
# Checkpoint and restart: bitwise on 2 ranks, within 1e-10 from 2 ranks to 1, refusals.
add_test(NAME restart COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-restart.py $<TARGET_FILE:icepic>
                              ${CMAKE_CURRENT_BINARY_DIR}/restart)
set_tests_properties(restart PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 900)

# The ridging check with the wind from each side of the basin.
add_test(NAME ridging_directions COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-ridging.py $<TARGET_FILE:icepic> ${CMAKE_CURRENT_BINARY_DIR}/ridging_directions)
set_tests_properties(ridging_directions PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600)
# The kernel at coasts: no weight across land, a uniform cover at rest stays so, box2001's initial fields (1 and 2 ranks).
add_test(NAME coast_kernel COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-coast.py $<TARGET_FILE:icepic> ${CMAKE_CURRENT_BINARY_DIR}/coast)
set_tests_properties(coast_kernel PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600)
add_test(NAME land_mask COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-land.py $<TARGET_FILE:icepic> ${CMAKE_CURRENT_BINARY_DIR}/land)
set_tests_properties(land_mask PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600)

# Stiff and extreme cases (tests/check-stability.py): every case completes or stops cleanly, with its checks.
add_test(NAME stability COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-stability.py $<TARGET_FILE:icepic>)
set_tests_properties(stability PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600)
# The tide model against the analytic standing wave of a channel, on 1 and 2 ranks.
add_test(NAME tide_channel COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-tide.py $<TARGET_FILE:icepic>)
set_tests_properties(tide_channel PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 300)
# Liaodong Bay: the 72 h scene on 2 ranks and its checks (mass, land, tide, M2 in the ice speed, ice edge).
add_test(NAME liaodong COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-liaodong.py --icepic $<TARGET_FILE:icepic> --ranks 2)
set_tests_properties(liaodong PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600)
# The same bay on gridded inputs from netCDF files (options/liaodong-gridded.opts: a synthetic storm and ice chart)
add_test(NAME liaodong_gridded COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-liaodong.py --icepic $<TARGET_FILE:icepic>
                                       --ranks 2 --scene options/liaodong-gridded.opts)
set_tests_properties(liaodong_gridded PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600)
# A scene leaves out what it does not use: the ridging scene creates no tide model and no probes.
add_test(NAME leave_out COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-leave-out.sh $<TARGET_FILE:icepic>)
set_tests_properties(leave_out PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 300)
# Error against run time, quick mode (tools/error-vs-runtime.py): its error figures (no timings are asserted).
add_test(NAME error_vs_runtime_quick COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-studies.py error-vs-runtime $<TARGET_FILE:icepic>)
set_tests_properties(error_vs_runtime_quick PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 900)
# The scaling study, quick mode (tools/scaling.py): the two smallest sizes of each scene complete, solves converge (no timings are asserted).
add_test(NAME scaling_quick COMMAND ${PYTHON_H5PY} ${CMAKE_CURRENT_SOURCE_DIR}/check-studies.py scaling $<TARGET_FILE:icepic>)
set_tests_properties(scaling_quick PROPERTIES ENVIRONMENT "${TEST_ENV}" TIMEOUT 600)
# tests/stability.c and its masks are what tests/check-stability.py --harness writes from the suite's cases.
add_test(NAME stability_harness_current COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check-stability.py --harness-check)
set_tests_properties(stability_harness_current PROPERTIES ENVIRONMENT "${TEST_ENV}")
