# estimate: the estimation pipeline (estimate/estimate.h): per trial orientations, joint axes, RFU
# corrections and joint angles as typed values (eval/estimates.h), and their files as one sink.
# Between eval (which scores typed estimates or their files) and study (which runs it).
add_library(estimate src/estimate.cc src/estimates_write.cc)
target_include_directories(estimate PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(estimate PUBLIC eval rfu dataset PRIVATE fmt::fmt rfulab_warnings)
