grancorr_add_test(test_formats
  SOURCES test_lees_edwards.cpp
  LIBS grancorr_formats)
