/* Harness runs of the stability suite, one per case (no code: the executable is src/main.c).
 * Written by tests/check-stability.py --harness; edit the cases there. Each run enforces its checks itself:
 * mass to 1e-12 and the grid bounds every step (exit 77), finite fields (exit 72), the ice speed
 * below -check_speed_max (exit 77), and a momentum solve that converges or is retried (exit 91).
 * The cases that stop by design (zeta_1e12_jfnk, dt_3600_checked) are checked by the suite only. */

/*TEST

  testset:
    args: -grid_nx 20 -grid_ny 20 -grid_lx 8000 -grid_ly 8000 -ice_init_box 0,4000,0,8000 -wind_speed 15
    args: -ts_dt 60 -ts_max_time 3600 -output_fields 0 -icepic_quiet

    # reference (Table 1)
    test:
      suffix: reference
      args: -check_speed_max 0.4643 -output_prefix stability_reference

    # stiff: zeta_0 1e9
    test:
      suffix: zeta_1e9
      nsize: {{1 2 3}separate output}
      args: -ice_zeta_max 1e9 -check_speed_max 0.4643 -output_prefix stability_zeta_1e9

    # stiff: zeta_0 1e12
    test:
      suffix: zeta_1e12
      nsize: {{1 2 3}separate output}
      args: -ice_zeta_max 1e12 -check_speed_max 0.4643 -output_prefix stability_zeta_1e12

    # stiff: eccentricity 1
    test:
      suffix: ecc_1
      args: -ice_eccentricity 1 -check_speed_max 0.4643 -output_prefix stability_ecc_1

    # stiff: eccentricity 3
    test:
      suffix: ecc_3
      args: -ice_eccentricity 3 -check_speed_max 0.4643 -output_prefix stability_ecc_3

    # stiff: pressure exponent 30
    test:
      suffix: jexp_30
      nsize: {{1 2 3}separate output}
      args: -ice_pressure_exponent 30 -check_speed_max 0.4643 -output_prefix stability_jexp_30

    # stiff: tanh cap, zeta_0 1e12
    test:
      suffix: zeta_1e12_tanh
      args: -ice_zeta_max 1e12 -ice_viscosity_cap tanh -check_speed_max 0.4643
      args: -output_prefix stability_zeta_1e12_tanh

    # stiff: zeta_0 1e12, tanh cap, Newton matrix, LU
    test:
      suffix: zeta_1e12_tanh_newton_lu
      args: -ice_zeta_max 1e12 -ice_viscosity_cap tanh -momentum_jacobian newton -pc_type lu
      args: -check_speed_max 0.4643 -output_prefix stability_zeta_1e12_tanh_newton_lu

    # stiff: zeta_0 1e12, primal-dual Newton, full steps, LU
    test:
      suffix: zeta_1e12_primaldual_lu
      args: -ice_zeta_max 1e12 -momentum_jacobian primaldual -snes_linesearch_type basic -pc_type lu
      args: -check_speed_max 0.4643 -output_prefix stability_zeta_1e12_primaldual_lu

    # stiff: zeta_0 1e12, tanh cap, primal-dual Newton, full steps, LU
    test:
      suffix: zeta_1e12_tanh_primaldual_lu
      args: -ice_zeta_max 1e12 -ice_viscosity_cap tanh -momentum_jacobian primaldual
      args: -snes_linesearch_type basic -pc_type lu -check_speed_max 0.4643
      args: -output_prefix stability_zeta_1e12_tanh_primaldual_lu

    # stiff: zeta_0 1e9, replacement pressure
    test:
      suffix: zeta_1e9_replacement
      args: -ice_zeta_max 1e9 -ice_replacement_pressure -check_speed_max 0.4643
      args: -output_prefix stability_zeta_1e9_replacement

    # stiff: zeta_0 1e12, replacement pressure
    test:
      suffix: zeta_1e12_replacement
      nsize: {{1 2 3}separate output}
      args: -ice_zeta_max 1e12 -ice_replacement_pressure -check_speed_max 0.4643
      args: -output_prefix stability_zeta_1e12_replacement

    # stiff: zeta_0 1e12, replacement pressure, tanh cap, Newton matrix, LU
    test:
      suffix: zeta_1e12_replacement_tanh_newton_lu
      args: -ice_zeta_max 1e12 -ice_replacement_pressure -ice_viscosity_cap tanh -momentum_jacobian newton
      args: -pc_type lu -check_speed_max 0.4643 -output_prefix stability_zeta_1e12_replacement_tanh_newton_lu

    # no wind: ice edge under its own pressure
    test:
      suffix: no_wind
      args: -wind_speed 0 -check_speed_max 0.37 -output_prefix stability_no_wind

    # no wind, replacement pressure: ice at rest stays at rest
    test:
      suffix: no_wind_replacement
      args: -wind_speed 0 -ice_replacement_pressure -check_snes_its_max 2 -check_speed_max 1e-06
      args: -output_prefix stability_no_wind_replacement

    # calm: full cover at rest, no wind, no current
    test:
      suffix: calm
      nsize: {{1 2 3}separate output}
      args: -ice_init_box 0,8000,0,8000 -wind_speed 0 -check_snes_its_max 1 -check_speed_max 1e-06
      args: -output_prefix stability_calm

    # calm: full cover at rest, replacement pressure
    test:
      suffix: calm_replacement
      args: -ice_init_box 0,8000,0,8000 -wind_speed 0 -ice_replacement_pressure -check_snes_its_max 1
      args: -check_speed_max 1e-06 -output_prefix stability_calm_replacement

    # N_max wall: full cover, 40 m/s
    test:
      suffix: nmax_wall
      nsize: {{1 2 3}separate output}
      args: -ice_init_box 0,8000,0,8000 -wind_speed 40 -check_speed_max 1.238
      args: -output_prefix stability_nmax_wall

    # thin ice: 1 mm
    test:
      suffix: thin_1mm
      args: -ice_init_thickness 0.001 -check_speed_max 0.4643 -output_prefix stability_thin_1mm

    # thin ice: 1 mm, minimum mass 1e-3 kg/m^2
    test:
      suffix: thin_1mm_mass_min_1e_3
      args: -ice_init_thickness 0.001 -momentum_mass_min 1e-3 -check_speed_max 0.4643
      args: -output_prefix stability_thin_1mm_mass_min_1e-3

    # thin ice: 1 mm, dt 1 s, minimum mass 1e-3 kg/m^2
    test:
      suffix: thin_1mm_dt_1_mass_min_1e_3
      args: -ice_init_thickness 0.001 -momentum_mass_min 1e-3 -ts_dt 1 -ts_max_time 600
      args: -check_speed_max 0.4643 -output_prefix stability_thin_1mm_dt_1_mass_min_1e-3

    # minimum mass 1e-3 kg/m^2
    test:
      suffix: mass_min_1e_3
      args: -momentum_mass_min 1e-3 -check_speed_max 0.4643 -output_prefix stability_mass_min_1e-3

    # minimum mass 100 kg/m^2
    test:
      suffix: mass_min_100
      args: -momentum_mass_min 100 -check_speed_max 0.4643 -output_prefix stability_mass_min_100

    # low concentration: 0.01
    test:
      suffix: conc_0_01
      args: -ice_init_concentration 0.01 -check_speed_max 0.4643 -output_prefix stability_conc_0.01

    # low concentration: 0.2
    test:
      suffix: conc_0_2
      args: -ice_init_concentration 0.2 -check_speed_max 0.4643 -output_prefix stability_conc_0.2

    # one particle per cell
    test:
      suffix: one_particle
      args: -particles_per_cell 1 -check_speed_max 0.4643 -output_prefix stability_one_particle

    # wind 40 m/s
    test:
      suffix: wind_40
      args: -wind_speed 40 -check_speed_max 1.238 -output_prefix stability_wind_40

    # current 2 m/s
    test:
      suffix: current_2
      args: -current_speed 2 -current_direction 90 -check_speed_max 3.464 -output_prefix stability_current_2

    # Coriolis at 80 N
    test:
      suffix: coriolis_80n
      args: -coriolis_f 1.436e-4 -check_speed_max 0.4643 -output_prefix stability_coriolis_80n

    # strong tilt: slope 1e-4
    test:
      suffix: tilt_1e_4
      args: -tilt_type uniform -tilt_slope_x -1e-4 -check_speed_max 1.049 -output_prefix stability_tilt_1e-4

    # dt 1 s
    test:
      suffix: dt_1
      args: -ts_dt 1 -ts_max_time 600 -check_speed_max 0.4643 -output_prefix stability_dt_1

    # dt 600 s
    test:
      suffix: dt_600
      args: -ts_dt 600 -ts_max_time 7200 -check_speed_max 0.4643 -output_prefix stability_dt_600

    # dt 3600 s (Courant check off)
    test:
      suffix: dt_3600
      args: -ts_dt 3600 -ts_max_time 14400 -check_courant_max 0 -check_speed_max 0.4643
      args: -output_prefix stability_dt_3600

    # channel two cells wide (land mask)
    test:
      suffix: channel
      args: -grid_mask_file ${srcdir}/data/channel.txt -ice_init_box 0,2000,0,8000 -check_speed_max 0.4643
      args: -output_prefix stability_channel

    # bay one cell wide (land mask)
    test:
      suffix: bay
      args: -grid_mask_file ${srcdir}/data/bay.txt -ice_init_box 2000,6400,0,8000 -wind_direction 270
      args: -check_speed_max 0.4643 -output_prefix stability_bay

    # corner: wind from 225
    test:
      suffix: corner_225
      args: -ice_init_box 0,8000,0,8000 -wind_direction 225 -check_speed_max 0.4643
      args: -output_prefix stability_corner_225

    # into the wall at speed: u0 1 m/s, 40 m/s
    test:
      suffix: wall_at_speed
      args: -momentum_u0 1 -wind_speed 40 -ice_init_box 2000,8000,0,8000 -check_speed_max 2.738
      args: -output_prefix stability_wall_at_speed

    # resolution 10 m
    test:
      suffix: res_10m
      args: -grid_lx 200 -grid_ly 200 -ice_init_box 0,100,0,200 -ts_dt 2 -ts_max_time 120
      args: -check_speed_max 0.4643 -output_prefix stability_res_10m

    # resolution 10 km
    test:
      suffix: res_10km
      args: -grid_lx 200000 -grid_ly 200000 -ice_init_box 0,100000,0,200000 -ts_dt 3600 -ts_max_time 86400
      args: -check_speed_max 0.4643 -output_prefix stability_res_10km

TEST*/
