/* Harness runs of the icepic application (no code: the executable is src/main.c).
 * PETSc's gmakegentest.py turns each TEST block below into a run script; petscdiff compares its
 * output with tests/output/. petscdiff masks floating-point numbers, so the outputs compare
 * counts and status lines, and every numerical figure is checked by the program itself
 * (-check_* options) or by a script, with its own tolerance. The coarse ridging run (800 m cells,
 * h0 500 m, dt 60 s, 16 h) fails unless its ridge height is within 8 % and its profile L2 error within
 * 6 % of the analytic ones (measured: -6.6 % and 4.95 %); every run checks its mass to 1e-12. The short
 * Liaodong Bay run (6 h after a 12 h tidal spin-up) names its data files from ${srcdir}, since the
 * scene's own paths are relative to the top of the checkout. */

/*TEST

  test:
    suffix: basin
    nsize: {{1 2 3}separate output}
    args: -options_file ${srcdir}/../options/basin.opts -ts_max_time 600 -icepic_quiet -output_prefix basin_out

  test:
    suffix: rotation
    nsize: {{1 3}separate output}
    args: -options_file ${srcdir}/../options/rotation.opts -ts_max_time 21600 -transport {{pic upwind}separate output} -particles_jitter 0.5
    args: -output_interval 0 -output_prefix rotation_out

  test:
    suffix: ridging_coarse
    nsize: {{1 2}separate output}
    args: -options_file ${srcdir}/../options/ridging.opts -grid_nx 25 -grid_ny 25 -kernel_h0 500 -ts_dt 60 -icepic_quiet -output_fields 0
    args: -ridging_height_tol 0.08 -ridging_l2_tol 0.06 -output_prefix ridging_coarse

  # the paper's SPH density (Eq. 16) with Eq. 17's smoothing length floored at 1.25 initial particle spacings
  # (docs/ridging.md), on the coarse run and its tolerances (measured: -5.3 % and 2.5 % with the SPH density's
  # mass-weighted G2P, -6.0 % and 3.6 % with the kernel's weights; Eq. 17 literal: +258 %)
  test:
    suffix: ridging_coarse_sph
    nsize: {{1 2}separate output}
    timeoutfactor: 5
    args: -options_file ${srcdir}/../options/ridging.opts -grid_nx 25 -grid_ny 25 -kernel_h0 500 -ts_dt 60 -icepic_quiet -output_fields 0
    args: -kernel_density sph -particles_h0_floor 1.25 -ridging_height_tol 0.08 -ridging_l2_tol 0.06 -ridging_cross_tol 0.02
    args: -output_prefix ridging_coarse_sph

  # the viewers TSSolve() would honour, read at the end of a run IcePIC steps itself: no unused-option stop (exit 62)
  test:
    suffix: ts_viewers
    args: -options_file ${srcdir}/../options/basin.opts -ts_max_time 600 -icepic_quiet -output_fields 0
    args: -ts_converged_reason -ts_view -output_prefix ts_viewers

  # -options_unused warn: a misspelt option is listed as a warning and the run goes on
  test:
    suffix: options_unused_warn
    args: -options_file ${srcdir}/../options/basin.opts -ts_max_time 600 -icepic_quiet -output_fields 0 -wind_sped 3
    args: -options_unused warn -output_prefix options_unused_warn

  # the SPH density on the paper's grid (400 m, h0 250 m) at dt = 30 s, held to the targets of docs/ridging.md: ridge
  # height and profile within 5 %, cross-wind variation within 2 % (measured -2.31 %, 1.62 %, 0.91 % with the SPH
  # density's mass-weighted G2P; -2.36 %, 1.40 %, 0.63 % with the kernel's weights)
  test:
    suffix: ridging_sph
    nsize: 2
    timeoutfactor: 6
    args: -options_file ${srcdir}/../options/ridging.opts -ts_dt 30 -icepic_quiet -output_fields 0 -kernel_density sph
    args: -particles_h0_floor 1.25 -ridging_height_tol 0.05 -ridging_l2_tol 0.05 -ridging_cross_tol 0.02 -output_prefix ridging_sph

  # the paper's scheme end to end: the SPH density as above and the two half steps of Sec. 3.2 (U implicit and V
  # explicit, then V implicit and U explicit); measured -5.3 %, 2.5 % and 0.29 % across the wind (-6.0 %, 3.5 % and
  # 0.39 % with the kernel's G2P weights)
  test:
    suffix: ridging_coarse_paper
    nsize: {{1 2}separate output}
    timeoutfactor: 5
    args: -options_file ${srcdir}/../options/ridging.opts -grid_nx 25 -grid_ny 25 -kernel_h0 500 -ts_dt 60 -icepic_quiet -output_fields 0
    args: -kernel_density sph -particles_h0_floor 1.25 -momentum_scheme split -ridging_height_tol 0.08 -ridging_l2_tol 0.06
    args: -ridging_cross_tol 0.02 -output_prefix ridging_coarse_paper

  # IcePIC's block ILU chosen by name as PETSc's own types are (PCRegister): one level on every row of each rank's block
  test:
    suffix: ridging_coarse_bandilu
    nsize: 2
    args: -options_file ${srcdir}/../options/ridging.opts -grid_nx 25 -grid_ny 25 -kernel_h0 500 -ts_dt 60 -icepic_quiet -output_fields 0
    args: -ridging_height_tol 0.08 -ridging_l2_tol 0.06 -momentum_mat_type baij -pc_type bjacobi -sub_pc_type bandilu
    args: -sub_pc_bandilu_level 1 -output_prefix ridging_coarse_bandilu

  # the same with each row's level from its coupling (-pc_bandilu_auto_tol), at most 3
  test:
    suffix: ridging_coarse_bandilu_auto
    nsize: 2
    args: -options_file ${srcdir}/../options/ridging.opts -grid_nx 25 -grid_ny 25 -kernel_h0 500 -ts_dt 60 -icepic_quiet -output_fields 0
    args: -ridging_height_tol 0.08 -ridging_l2_tol 0.06 -momentum_mat_type baij -pc_type bjacobi -sub_pc_type bandilu
    args: -sub_pc_bandilu_level 3 -sub_pc_bandilu_auto_tol 0.3 -output_prefix ridging_coarse_bandilu_auto

  # geometric multigrid on the staggered grid (IcePIC's transfers, Galerkin coarse operators): a coast with an island,
  # a headland and open east and south sides, 4 levels
  test:
    suffix: mg_coast
    nsize: {{1 2}separate output}
    args: -options_file ${srcdir}/../options/basin.opts -grid_nx 32 -grid_ny 32 -grid_mask_file ${srcdir}/data/coast_open.txt
    args: -grid_east open -grid_south open -ice_init_box 0,16000,0,16000 -wind_direction 315 -ts_max_time 1800 -icepic_quiet
    args: -output_fields 0 -pc_type mg -output_prefix mg_coast

  test:
    suffix: liaodong_short
    nsize: {{1 2}separate output}
    args: -options_file ${srcdir}/../options/liaodong.opts -ts_max_time 21600 -tide_spinup 43200 -icepic_quiet -output_fields 0
    args: -grid_mask_file ${srcdir}/../options/data/liaodong/mask_0.1deg.txt -ice_init_file ${srcdir}/../options/data/liaodong/ice_0.1deg.txt
    args: -wind_file ${srcdir}/../options/data/liaodong/wind_north_event.csv -tide_depth_file ${srcdir}/../options/data/liaodong/depth_0.1deg.txt
    args: -output_prefix liaodong_short

  test:
    suffix: box2001_short
    timeoutfactor: 4
    args: -options_file ${srcdir}/../options/box2001.opts -options_file ${srcdir}/../options/solvers/asm-bandilu.opts
    args: -ts_max_time 7200 -icepic_quiet -output_fields 0
    args: -output_prefix box2001_short

  # The same box at twice the resolution, from the one option: the land rim, the ramp of concentration and the
  # forcing fields are analytic, so no scene file or data file changes
  test:
    suffix: box2001_160
    nsize: 2
    timeoutfactor: 4
    args: -options_file ${srcdir}/../options/box2001.opts -options_file ${srcdir}/../options/solvers/asm-bandilu.opts
    args: -grid_n 160 -ts_max_time 7200 -icepic_quiet -output_fields 0
    args: -output_prefix box2001_160

  # box2001 with the default solver, whose blocks' ILU keeps its factors in single precision (true) or double: the
  # same summary at 80^2 and 160^2, 1 and 2 ranks
  test:
    suffix: box2001_default
    nsize: {{1 2}separate output}
    timeoutfactor: 4
    args: -options_file ${srcdir}/../options/box2001.opts -grid_n {{80 160}separate output} -ts_max_time 7200
    args: -sub_pc_bandilu_single {{true false}separate output} -icepic_quiet -output_fields 0 -output_prefix box2001_default

  # Ice at rest (no wind, no current, no Coriolis) is the exact solution: each step converges at once (0 or 1
  # nonlinear iterations) on the absolute tolerance from its forces, not on -snes_rtol, which rounding cannot meet.
  test:
    suffix: calm_start
    nsize: {{1 2}separate output}
    args: -grid_nx 25 -grid_ny 20 -grid_lx 10000 -grid_ly 8000 -ice_init_box 0,10000,0,8000 -ice_init_thickness 0.3
    args: -ice_init_concentration 0.9 -particles_per_cell 3 -wind_speed 0 -current_speed 0 -coriolis_f 0 -ts_dt 60
    args: -ts_max_time 600 -check_snes_its_max 1 -icepic_quiet -output_fields 0 -output_prefix calm_start

  # Ice on the west half at rest under its own pressure: with the replacement pressure it stays at rest, and each step
  # takes at most 2 nonlinear iterations (it took 32 before the force-scale tolerance).
  test:
    suffix: rest_replacement
    nsize: {{1 2}separate output}
    args: -grid_nx 20 -grid_ny 20 -grid_lx 8000 -grid_ly 8000 -ice_init_box 0,4000,0,8000 -wind_speed 0
    args: -ice_replacement_pressure -ts_dt 60 -ts_max_time 3600 -check_snes_its_max 2 -check_speed_max 1e-6
    args: -icepic_quiet -output_fields 0 -output_prefix rest_replacement

  # A full cover at rest under a wind file that is calm for an hour, then blows 20 m/s: at most 2 nonlinear iterations
  # a step while calm (the first run, to 1 h), and the whole run completes with its mass and speed checks (the second,
  # to 2 h).
  testset:
    nsize: {{1 2}separate output}
    args: -grid_nx 20 -grid_ny 20 -grid_lx 8000 -grid_ly 8000 -ice_init_box 0,8000,0,8000 -ice_init_thickness 0.3
    args: -wind_file ${srcdir}/data/wind_calm_then_20.csv -ts_dt 60 -icepic_quiet -output_fields 0
    args: -output_prefix calm_then_wind
    test:
      suffix: calm_then_wind_calm
      args: -ts_max_time 3600 -check_snes_its_max 2
    test:
      suffix: calm_then_wind
      args: -ts_max_time 7200

TEST*/
