# rfu algorithms checked on simulated data: the tests that generate a dataset with simgen (MuJoCo)
# and check an rfu/ algorithm on it against the simulation's truth. tests/rfu links rfu alone.
rfulab_test(joint_axis_walking_test joint_axis_walking_test.cc rfu simgen dataset)
rfulab_test(joint_axis_acc_walking_test joint_axis_acc_walking_test.cc rfu simgen dataset)
rfulab_test(alignment_walking_test alignment_walking_test.cc rfu simgen dataset)
rfulab_test(joint_center_walking_test joint_center_walking_test.cc rfu simgen dataset)
