# Emscripten build of the GL-free core library and the browser module (web/, docs/web.md).
#   emcmake cmake -S . -B build-wasm -DCMAKE_BUILD_TYPE=Release   (scripts/web.sh does it)
# Included by CMakeLists.txt only when the compiler is em++. Emscripten's toolchain confines
# find_package to its own sysroot, and the host's /usr/include must not be searched (glibc
# headers next to musl's), so the header-only dependencies are linked one by one from the
# host's Debian packages into a folder of their own and given the targets the library uses.
set(_ts_host_include "/usr/include" CACHE PATH "Where the header-only host packages live (glm, toml++, tinygltf, nlohmann)")
set(_ts_shim ${CMAKE_BINARY_DIR}/host-headers)
file(MAKE_DIRECTORY ${_ts_shim})
foreach(h glm toml++ nlohmann tiny_gltf.h)
  if(NOT EXISTS ${_ts_host_include}/${h})
    message(FATAL_ERROR "Emscripten build: ${_ts_host_include}/${h} not found (scripts/install-deps.sh installs it)")
  endif()
  file(CREATE_LINK ${_ts_host_include}/${h} ${_ts_shim}/${h} SYMBOLIC)
endforeach()
add_library(glm::glm INTERFACE IMPORTED)
set_target_properties(glm::glm PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${_ts_shim})
add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED)
set_target_properties(tomlplusplus::tomlplusplus PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${_ts_shim})
# No pthreads in the page: parallel_for runs its blocks on the calling thread (the library
# copes with thread creation failing, and the page steps with threads = 1).
add_library(Threads::Threads INTERFACE IMPORTED)

# Wasm has no fused multiply-add instruction (before relaxed SIMD); std::fma goes to musl's
# fmaf, which is exact, so the portable kernels give the native build's bits (the pose hash
# test, scripts/test-web.sh, checks it). Exceptions: native wasm exceptions, so the C API can
# turn InputError into a message instead of an abort.
add_compile_options(-fwasm-exceptions)
add_link_options(-fwasm-exceptions)
set(TREESWAY_BUILD_RENDER OFF CACHE BOOL "" FORCE)
set(TREESWAY_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(TREESWAY_BUILD_BENCH OFF CACHE BOOL "" FORCE)
