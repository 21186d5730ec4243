#!/usr/bin/env bash
# `icepic -help` must list every option of the stable interface, each with a unit in its text.
set -u
exe=$1
help=$("$exe" -help 2>&1)
fail=0
for o in grid_nx grid_ny grid_lx grid_ly ice_init_box ice_init_thickness ice_init_concentration particles_per_cell \
         wind_speed wind_direction current_speed current_direction coriolis_f ice_density water_density air_density \
         air_drag water_drag ice_friction_angle ice_zeta_max ice_eccentricity ice_pressure_exponent ice_nmax ts_dt \
         check_speed_max ts_max_time output_prefix tide_constituents tide_amplitudes tide_phases tide_depth_file \
         tide_depth tide_depth_min tide_bottom_drag tide_spinup tide_ramp tide_dt; do
  line=$(printf '%s\n' "$help" | grep -m1 -- "^ *-$o ")
  if [ -z "$line" ]; then echo "FAIL: -$o is not listed"; fail=1; continue; fi
  # -ts_dt and -ts_max_time: IcePIC lists them with its units before PETSc does
  if ! printf '%s\n' "$line" | grep -qE '\((m|m/s|1/s|1|s|cells|degrees|kg/m\^3|N s/m\^2|path|names)[),]'; then
    echo "FAIL: -$o has no unit: $line"; fail=1
  fi
done
# a list option's default in words: PETSc 3.18's -help prints only the first value of a list
for o in ice_init_box grid_lonlat_box probe_xy probe_lonlat tide_amplitudes tide_phases; do
  line=$(printf '%s\n' "$help" | grep -m1 -- "^ *-$o ")
  if ! printf '%s\n' "$line" | grep -qE 'default'; then echo "FAIL: -$o does not say its default: $line"; fail=1; fi
done
[ $fail -eq 0 ] && echo "all stable options listed with units, and the lists with their defaults" || exit 1
