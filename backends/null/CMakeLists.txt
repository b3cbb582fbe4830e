target_sources(opal_objects PRIVATE null_device.cpp)
