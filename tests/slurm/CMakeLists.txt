# The Slurm recipe of docs/sweeps.md on a one-node Slurm started by the test (slurm-wlm + munge; skipped, with
# the reason, where they are missing or cannot start).
add_test(NAME slurm.sweep_array
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep_test.py $<TARGET_FILE:rfulab>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm.sweep_array PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
