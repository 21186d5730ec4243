/* Harness runs of the icepic application (no code: the executable is src/main.c).
 * PETSc's gmakegentest.py turns each TEST block below into a run script; petscdiff compares its
 * output with tests/output/. petscdiff masks floating-point numbers, so the outputs compare
 * counts and status lines, and every numerical figure is checked by the program itself
 * (-check_* options) or by a script, with its own tolerance. */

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

TEST*/
