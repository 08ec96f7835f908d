rfulab_test(stats_test stats_test.cc eval)
rfulab_test(gimbal_deviation_test gimbal_deviation_test.cc eval)
rfulab_test(gimbal_study_test gimbal_study_test.cc eval simgen)
rfulab_test(allan_test allan_test.cc eval simgen)
