# gouge's output in the ParaView that Debian 12 ships, run in a cached Debian 12 root (debootstrap,
# scripts/paraview/debian_root.sh): every VTK file read by ParaView's readers, scripts/paraview/gouge_open.py
# under pvbatch to a checked picture. The first run on a machine builds the root (several minutes).
add_test(NAME paraview_end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/paraview_e2e.sh $<TARGET_FILE:gouge> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/paraview_work)
# COST: started first, so that a first run's root build overlaps the rest of the suite
set_tests_properties(paraview_end_to_end PROPERTIES LABELS "paraview" TIMEOUT 2400 COST 100000)
