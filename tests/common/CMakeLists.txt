chessarm_add_test(common SOURCES expected_test.cpp args_test.cpp DEPS chessarm::common chessarm_app)
