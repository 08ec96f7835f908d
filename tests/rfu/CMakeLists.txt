rfulab_test(quat_test quat_test.cc rfu)
rfulab_test(euler_test euler_test.cc rfu)
rfulab_test(complementary_filter_test complementary_filter_test.cc rfu)
rfulab_test(filters_test filters_test.cc rfu)
