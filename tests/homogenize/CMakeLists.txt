# homogenize/ tests (docs/theory/homogenization.md): each asserts against a closed form or a hand computation.
gouge_add_test(homogenize_kernel_test SOURCES cg_kernel_test.cpp LIBS gouge_homogenize LABELS unit)
gouge_add_test(homogenize_fields_test SOURCES cg_fields_test.cpp LIBS gouge_homogenize LABELS physics)
gouge_add_test(homogenize_steady_state_test SOURCES steady_state_test.cpp LIBS gouge_homogenize LABELS unit)
gouge_add_test(homogenize_band_thickness_test SOURCES band_thickness_test.cpp LIBS gouge_homogenize LABELS physics)
gouge_add_test(homogenize_export_test SOURCES export_test.cpp LIBS gouge_homogenize LABELS unit)
gouge_add_test(homogenize_profiles_test SOURCES profiles_test.cpp LIBS gouge_homogenize LABELS physics)
gouge_add_test(homogenize_run_measures_test SOURCES run_measures_test.cpp LIBS gouge_homogenize LABELS unit)
gouge_add_test(homogenize_timeseries_reader_test SOURCES timeseries_reader_test.cpp LIBS gouge_dem LABELS unit)
# `gouge homogenize` on a real tiny run (runs the gouge binary, about 15 s).
gouge_add_test(homogenize_e2e_test SOURCES homogenize_e2e_test.cpp LIBS gouge_dem gouge_homogenize LABELS e2e)
add_dependencies(homogenize_e2e_test gouge)
# The steady value and its error on recorded real series (tests/homogenize/data/) and synthetic ones.
gouge_add_test(homogenize_steady_value_test SOURCES steady_value_test.cpp LIBS gouge_common LABELS unit)
# The internal length from the flow rule on a synthetic steady profile.
gouge_add_test(homogenize_internal_length_test SOURCES internal_length_test.cpp LIBS gouge_homogenize LABELS unit)
