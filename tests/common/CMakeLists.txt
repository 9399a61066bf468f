gouge_add_test(test_common_toml_input SOURCES test_toml_input.cpp LIBS gouge_common LABELS unit)
gouge_add_test(test_common_key_schema SOURCES test_key_schema.cpp LIBS gouge_common LABELS unit)
gouge_add_test(test_common_declared_keys SOURCES test_declared_keys.cpp
               LIBS gouge_dem gouge_cosserat gouge_homogenize LABELS unit)
# The layering: cosserat/ includes nothing of dem/, homogenize/ only dem/snapshot.h, common/ none of the three.
add_test(NAME common_include_arrows COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/include_arrows.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(common_include_arrows PROPERTIES LABELS "unit")
