rfulab_test(cli_test cli_test.cc dataset)
add_dependencies(cli_test rfulab)
