# Consumers of an installed Opal SDK:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<opal prefix>
#   cmake --build build-consumer && ./build-consumer/consumer && ./build-consumer/reference_consumer
# The ctest test packaging_consumer (tests/abi) builds it against a fresh `cmake --install`.
cmake_minimum_required(VERSION 3.20)
project(opal_consumer LANGUAGES C)

# The runtime only (Opal::opal), as a shipped game links it.
find_package(Opal 0.2 REQUIRED)

add_executable(consumer consumer.c)
set_target_properties(consumer PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(consumer PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(consumer PRIVATE Opal::opal)

# A test against the CPU reference renderers (Opal::reference, which brings Opal::opal).
add_executable(reference_consumer reference_consumer.c)
set_target_properties(reference_consumer PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(reference_consumer PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(reference_consumer PRIVATE Opal::reference m)
