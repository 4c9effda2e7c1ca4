dd_opt_add_test(test_uv_disk SOURCES test_disk.cpp LIBS dd_opt::uv)
dd_opt_add_test(test_uv NO_ASAN SOURCES test_parameterize.cpp LIBS dd_opt::uv)
