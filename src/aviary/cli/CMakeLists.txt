add_executable(aviary main.cc)
