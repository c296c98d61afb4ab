add_executable(kinema main.cpp)
target_link_libraries(kinema PRIVATE kinema::cli)
kinema_apply_flags(kinema)
