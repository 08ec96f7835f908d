# rfu alone (no MuJoCo, no simgen): the algorithms on closed-form and planted data. Checks on
# simulated data: tests/integration.
rfulab_test(quat_test quat_test.cc rfu)
rfulab_test(euler_test euler_test.cc rfu)
rfulab_test(complementary_filter_test complementary_filter_test.cc rfu)
rfulab_test(filters_test filters_test.cc rfu)
rfulab_test(joint_axis_test joint_axis_test.cc rfu)
rfulab_test(alignment_test alignment_test.cc rfu)
rfulab_test(rfu_methods_test rfu_methods_test.cc rfu)
rfulab_test(edge_cases_test edge_cases_test.cc rfu)
rfulab_test(frame_conventions_test frame_conventions_test.cc rfu)
rfulab_test(joint_center_test joint_center_test.cc rfu)
rfulab_test(rfu_registry_test rfu_registry_test.cc rfu)
rfulab_test(multi_vector_test multi_vector_test.cc rfu)
