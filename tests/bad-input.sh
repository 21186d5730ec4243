#!/usr/bin/env bash
# Bad input must give a clear message naming the option, a non-zero exit and no hang, on 1, 2 and
# 3 ranks. Each case: extra arguments | a text the error output must contain.
set -u
exe=$1
opts=$2
mpiexec=${MPIEXEC:-mpiexec --oversubscribe}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cases=(
  "-wind_sped 10|option -wind_sped 10 was given but never used"
  "-ice_init_thickness -0.1|Option -ice_init_thickness: value -0.1 m is out of range"
  "-grid_nx 0|Option -grid_nx: value 0 is out of range"
  "-ice_init_concentration 1.5|Option -ice_init_concentration: value 1.5"
  "-wind_speed nan|Option -wind_speed: value nan. is not a finite number"
  "-ice_pressure_state passiv|-ice_pressure_state"
  "-ts_dt 0|Option -ts_dt: value 0. s is out of range"
  "-ice_init_box 0,30000,0,100|Option -ice_init_box: value 30000. m is out of range"
  "-output_prefix /nonexistent/dir/run|Option -output_prefix /nonexistent/dir/run: directory"
  "-options_file /nonexistent/scene.opts|/nonexistent/scene.opts"
  "-ts_init_time 100|Option -ts_init_time is not supported"
  "-momentum_solver mevp -momentum_evp_subcycles 0|Option -momentum_evp_subcycles: value 0 is out of range"
  "-momentum_solver mevp -momentum_evp_alpha nan|Option -momentum_evp_alpha"
  "-momentum_solver mevp -momentum_scheme split|Option -momentum_solver mevp needs"
  "-momentum_solver aevp -momentum_aevp_c 0|Option -momentum_aevp_c: value 0. (dimensionless) is out of range"
  "-momentum_solver aevp -momentum_aevp_alpha_min inf|Option -momentum_aevp_alpha_min"
  "-momentum_solver aevp -momentum_scheme split|Option -momentum_solver aevp needs"
  "-momentum_solver mvp|-momentum_solver"
  "-ice_eccentricity 0|Option -ice_eccentricity: value 0"
  "-check_speed_max 0.1|exceeds -check_speed_max 0.1 m/s"
  "-tide_constituents X2 -tide_amplitudes 1 -tide_depth 10 -grid_west open|unknown constituent X2"
  "-tide_amplitudes 0.5|-tide_dt need -tide_constituents (M2, S2, K1, O1): one was given without it"
  "-wind_file /nonexistent/wind.csv|Option -wind_file"
  "-grid_deg 0.1|Option -grid_deg needs -grid_lonlat_box"
  "-grid_n 60|Options -grid_n and -grid_nx/-grid_ny are incompatible"
  "-grid_land_rim 20|Option -grid_land_rim: value 20 is out of range"
  "-ice_init_concentration_ramp|Options -ice_init_concentration and -ice_init_concentration_ramp are incompatible"
  "-sub_pc_type bandilu -pc_type bjacobi -momentum_mat_type baij -sub_pc_bandilu_level 21|Option -sub_pc_bandilu_level 21 is not in [0, 20]"
  "-sub_pc_type bandilu -pc_type bjacobi -momentum_mat_type baij -sub_pc_bandilu_auto_tol 1|Option -sub_pc_bandilu_auto_tol 1. is not in [0, 1)"
  "-ridging_free_edge maybe|Option -ridging_free_edge: value maybe is not true or false"
  "-sub_pc_bandilu_single maybe|Option -sub_pc_bandilu_single: value maybe is not true or false"
  "-snow_thickness -0.2|Option -snow_thickness: value -0.2 m is out of range"
  "-ice_delta_floor smoth|-ice_delta_floor"
  "-momentum_jacobian primaldul|Unknown option primaldul for -momentum_jacobian"
  "-pc_type bjacobi -sub_pc_typ ilu|option -sub_pc_typ ilu was given but never used"
  "-momentum_mat_type baijj|Option -momentum_mat_type: baijj is not a storage the momentum assembly writes"
  "-momentum_mat_type mffd|Option -momentum_mat_type: mffd is not a storage"
  "-pc_type gamg -momentum_mat_type baij|Option -pc_type gamg needs the momentum matrix in points: give -momentum_mat_type aij"
  "-momentum_pc_carry -snes_lag_preconditioner 2|Options -momentum_pc_carry and -snes_lag_preconditioner both set"
  "-grid_partition diagonal|Unknown option diagonal for -grid_partition"
  "-momentum_pc_keep_rtol 1|Option -momentum_pc_keep_rtol: value 1. (dimensionless) is out of range; valid range is [0., 1.)"
  "-momentum_pc_keep_rtol 1e-3 -snes_lag_preconditioner 2|Options -momentum_pc_keep_rtol and -snes_lag_preconditioner both set"
  "-pc_type bjacobi -momentum_asm_overlap 2|Option -momentum_asm_overlap 2 needs -pc_type asm, not bjacobi"
  "-momentum_asm_overlap 2 -pc_type asm -pc_asm_overlap 1|Options -momentum_asm_overlap and -pc_asm_overlap both set"
  "-momentum_asm_overlap -2|Option -momentum_asm_overlap: value -2 is out of range"
  "-momentum_pc_carry_cost -2|Option -momentum_pc_carry_cost -2. is out of range: a rebuild's cost in linear iterations, >= 0, or -1"
  "-momentum_mf_kept -momentum_pc_carry false|Option -momentum_mf_kept needs -momentum_pc_carry or -momentum_pc_keep_rtol"
  "-momentum_asm_band_edges 20|Options -momentum_asm_band_edges and -momentum_asm_band_levels go together: -momentum_asm_band_edges given alone"
  "-momentum_asm_band_edges 20 -momentum_asm_band_levels 0|Option -momentum_asm_band_levels has 1 values; it needs one more than the 1 of -momentum_asm_band_edges"
  "-momentum_asm_band_edges 20 -momentum_asm_band_levels 0,21|Option -momentum_asm_band_levels: value 21 is out of range; valid range is [0, 20]"
  "-momentum_asm_band_edges 20,10 -momentum_asm_band_levels 0,1,2|Option -momentum_asm_band_edges must increase: 10 follows 20"
  "-momentum_asm_band_levels 2|Options -momentum_asm_band_edges and -momentum_asm_band_levels go together: -momentum_asm_band_levels given alone"
  "-momentum_asm_overlap -1 -momentum_asm_band_edges 20 -momentum_asm_band_levels 0,2|Option -momentum_asm_band_levels needs -momentum_asm_overlap >= 0"
  "-pc_type bjacobi -momentum_asm_band_edges 20 -momentum_asm_band_levels 0,2|Option -momentum_asm_band_levels needs -pc_type asm (the bands are its blocks), not bjacobi"
  "-pc_type asm -momentum_asm_overlap 2 -momentum_asm_band_edges 40 -momentum_asm_band_levels 0,2|Option -momentum_asm_band_edges: 40 is not in (0, 40)"
  "-pc_type asm -momentum_asm_overlap 2 -momentum_asm_band_edges 20 -momentum_asm_band_levels 0,2 -sub_pc_type jacobi|Option -momentum_asm_band_levels needs -sub_pc_type ilu, not jacobi"
  "-pc_type asm -momentum_asm_overlap 2 -momentum_asm_band_edges 20 -momentum_asm_band_levels 0,2 -sub_pc_factor_levels 1|Options -momentum_asm_band_levels and -sub_pc_factor_levels both set"
  "-momentum_asm_band_split row|Unknown option row for -momentum_asm_band_split"
  "-pc_type asm -momentum_asm_overlap 2 -momentum_asm_band_edges 20 -momentum_asm_band_levels 0,2 -momentum_asm_band_split rows -momentum_mat_type aij|Option -momentum_asm_band_split rows needs -momentum_mat_type baij (2 x 2 blocks), not aij"
  "-momentum_mf_kept -momentum_pc_carry -momentum_jacobian picard|Option -momentum_mf_kept needs -momentum_jacobian newton or primaldual, not picard"
  "-pc_type lu -pc_factor_mat_solver_type mumps -mat_mumps_icntl_999 40|option -mat_mumps_icntl_999 40 was given but never used"
  "-pc_type gamg -mat_coarsen_typo mis|option -mat_coarsen_typo mis was given but never used"
  "-momentum_jacobian jfnk -mat_mffd_typo ds|option -mat_mffd_typo ds was given but never used"
  "-check_speed_factor 0.5|Option -check_speed_factor: value 0.5 (dimensionless) is out of range"
  "-check_speed_factor nan|Option -check_speed_factor"
  "-kernel_h0 100 -kernel_support 1|Options -kernel_h0 100. m and -kernel_support 1. reach 100. m, which must exceed half the larger cell side, 200. m"
  "-check_courant_max -1|Option -check_courant_max: value -1. (cells per step) is out of range"
  "-ts_dt 3600 -ts_max_time 7200|more than -check_courant_max 1.: the step's pressure is that of its start"
  "-kernel_h0 50|Raise -kernel_h0 above 66.6667 m or -kernel_support above 4."
  "-check_snes_its_max -2|Option -check_snes_its_max: value -2 is out of range; valid range is [-1, 1000000]"
  "-ts_type cn|The theta method with theta = 0.5 does not damp this scene's stiffest mode"
  "-ts_type theta -ts_theta_theta 0.75|The theta method with theta = 0.75 does not damp this scene's stiffest mode"
  "-kernel_density sph -particles_per_cell 1|Option -kernel_density sph needs -particles_per_cell 2 or more, got 1"
  "-kernel_g2p massive|-kernel_g2p"
  "-kernel_density sph -kernel_sph_check_factor 0.5|Option -kernel_sph_check_factor: value 0.5 (dimensionless; or 0) is out of range"
  "-kernel_density sph -kernel_sph_check_factor nan|Option -kernel_sph_check_factor: value nan. is not a finite number"
  "-kernel_density sph -kernel_sph_check_mean 2|Option -kernel_sph_check_mean: value 2. (dimensionless; or 0) is out of range"
  "-kernel_density sph -kernel_sph_check_mean -0.1|Option -kernel_sph_check_mean: value -0.1 (dimensionless; or 0) is out of range"
  "-particles_h0_floor 11|Option -particles_h0_floor: value 11."
  "-ts_type pseudo|Option -ts_type pseudo cannot solve the momentum equation: pseudo-transient continuation grows its own step"
  "-momentum_jacobian jfnk -pc_type mg -ksp_type fgmres|Option -pc_type mg with a matrix-free operator (-momentum_jacobian jfnk)"
  "-snes_mf_operator -pc_type mg|Option -pc_type mg with a matrix-free operator (-snes_mf_operator)"
)
# Good input that PETSc reads late must not be taken for a misspelling: an external factorisation's
# options, GAMG's coarsening and eigenvalue estimate, and JFNK's differencing, are read at the first
# solve, after the set-up's check.
accepted=(
  "-pc_type lu -pc_factor_mat_solver_type mumps -mat_mumps_icntl_14 40"
  "-pc_type gamg -mat_coarsen_type mis -pc_gamg_esteig_ksp_max_it 12"
  "-momentum_jacobian jfnk -mat_mffd_type ds"
  "-pc_type asm -momentum_asm_overlap 2 -momentum_asm_band_edges 10,30 -momentum_asm_band_levels 0,2,1"
  "-pc_type asm -momentum_asm_overlap 2 -momentum_asm_band_edges 10,30 -momentum_asm_band_levels 0,2,1 -momentum_asm_band_split rows -momentum_mat_type baij"
)
# Bad input files and lists, on a plain scene of its own (the one above sets the wind and the ice by options).
printf -- "-grid_nx 40\n-grid_ny 40\n-grid_lx 16000\n-grid_ly 16000\n-ts_dt 60\n-output_fields 0\n" > "$work/plain.opts"
row0=$(printf '0 %.0s' $(seq 40))
{ for j in $(seq 40); do if [ "$j" -eq 6 ]; then echo "0 0 0 0 0 0 0 0.9 ${row0:16}"; else echo "$row0"; fi; done; } > "$work/mask_09.txt"
sed 's/0\.9/1.5/' "$work/mask_09.txt" > "$work/mask_15.txt"
long=$(printf '0 %.0s' $(seq 33999))
{ echo "${long}2"; echo "${long}0"; } > "$work/mask_long.txt" # 68 KB rows, longer than any fixed line buffer
row5=$(printf '0.5 %.0s' $(seq 40))
for j in $(seq 81); do echo "$row5"; done > "$work/ice_81.txt"
printf '0,5,0\n3600,5,0junk\n' > "$work/wind_junk.csv"
printf '0,5,0\n3600,5,0,1\n' > "$work/wind_4.csv"
probes17=$(printf '100,100,%.0s' $(seq 17))
file_cases=(
  "-grid_mask_file $work/mask_09.txt|row 6, column 8: '0.9'; values must be 0 (sea) or 1 (land)"
  "-grid_mask_file $work/mask_15.txt|row 6, column 8: '1.5'; values must be 0 (sea) or 1 (land)"
  "-grid_nx 34000 -grid_ny 2 -grid_lx 13600000 -grid_ly 800 -grid_mask_file $work/mask_long.txt|row 1, column 34000: '2'; values must be 0"
  "-ice_init_file $work/ice_81.txt|81 rows of values, but it needs 80"
  "-wind_file $work/wind_junk.csv|line 2 is not 'time (s), speed (m/s), direction (degrees)'"
  "-wind_file $work/wind_4.csv|line 2 is not 'time (s), speed (m/s), direction (degrees)'"
  "-probe_xy ${probes17%,}|Option -probe_xy: at most 16 probes"
  "-grid_nx nan|Option -grid_nx: value nan is not an integer"
  "-particles_per_cell 1e308|Option -particles_per_cell: value 1e308 is not an integer"
  "-ksp_max_it 2.5|Option -ksp_max_it: value 2.5 is not an integer"
)
fail=0
# run RANKS "ARGS": the scene with the extra arguments, its output in $work/log; returns its exit status
run() {
  # shellcheck disable=SC2086
  (cd "$work" && timeout 120 $mpiexec -n "$1" "$exe" -options_file "$opts" -ts_max_time 60 -output_prefix "$work/out" $2) > "$work/log" 2>&1
}
for n in 1 2 3; do
  for c in "${cases[@]}"; do
    args=${c%%|*}
    want=${c#*|}
    run "$n" "$args"
    rc=$?
    if [ $rc -eq 0 ]; then
      echo "FAIL n=$n [$args]: exit status 0"; fail=1
    elif [ $rc -eq 124 ]; then
      echo "FAIL n=$n [$args]: hung (killed after 120 s)"; fail=1
    elif ! grep -qF -- "$want" "$work/log"; then
      echo "FAIL n=$n [$args]: message lacks '$want'"; sed 's/^/    /' "$work/log" | head -n 12; fail=1
    else
      echo "pass n=$n [$args]: exit $rc, $(grep -m1 -F -- "$want" "$work/log" | sed 's/^\[[0-9]*\]PETSC ERROR: //' | cut -c1-110)"
    fi
  done
done
for n in 1 2 3; do
  for c in "${file_cases[@]}"; do
    args=${c%%|*}
    want=${c#*|}
    # shellcheck disable=SC2086
    (cd "$work" && timeout 120 $mpiexec -n "$n" "$exe" -options_file "$work/plain.opts" -ts_max_time 60 -output_prefix "$work/out" $args) > "$work/log" 2>&1
    rc=$?
    if [ $rc -eq 0 ] || [ $rc -eq 124 ] || ! grep -qF -- "$want" "$work/log"; then
      echo "FAIL n=$n [${args:0:80}]: exit $rc, message lacks '$want'"; sed 's/^/    /' "$work/log" | head -n 12; fail=1
    else
      echo "pass n=$n [${args:0:80}]: exit $rc, $(grep -m1 -F -- "$want" "$work/log" | sed 's/^\[[0-9]*\]PETSC ERROR: //' | cut -c1-110)"
    fi
  done
done
# -help prints every default, the probe lists' included, from initialised values
"$exe" -help -options_file "$work/plain.opts" > "$work/help" 2>&1
if grep -qF -- "-probe_xy <0.>" "$work/help" && grep -qF -- "-probe_lonlat <0.>" "$work/help"; then
  echo "pass: -help prints -probe_xy <0.> and -probe_lonlat <0.>"
else
  echo "FAIL: -help prints $(grep -F -- '-probe_xy' "$work/help")"; fail=1
fi
for n in 1 2; do
  for args in "${accepted[@]}"; do
    run "$n" "$args"
    rc=$?
    if [ $rc -ne 0 ]; then
      echo "FAIL n=$n [$args]: good input rejected, exit status $rc"; sed 's/^/    /' "$work/log" | head -n 12; fail=1
    else
      echo "pass n=$n [$args]: accepted"
    fi
  done
done
[ $fail -eq 0 ] && echo "all bad-input cases rejected cleanly" || exit 1
