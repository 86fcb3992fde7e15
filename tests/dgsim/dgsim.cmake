# dgsim tests (issue 3). They use the dgsim_core library and run the dgsim binary.
dgkit_add_test(NAME dgsim_allan_test SOURCES dgsim/dgsim_allan_test.cpp LIBS dgsim_core LABELS unit)
