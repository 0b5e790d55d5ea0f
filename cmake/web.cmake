# The browser module: the C API of web/api/ over the library.
#  - native build: treesway_web_hash, a small program that runs a scene file through the same
#    C API and prints the pose hash and trunk-top series (scripts/test-web.sh compares it with
#    the page's);
#  - Emscripten build: treesway_web.js + treesway_web.wasm, an ES module the page imports.
set(_ts_web_api ${CMAKE_CURRENT_SOURCE_DIR}/web/api/treesway_c.cpp)
if(EMSCRIPTEN)
  # size_t is 32 bits in wasm32: std::filesystem::file_size (64 bits) into a size_t warns, and
  # files there are far below 4 GiB. After -Wconversion, so it wins.
  target_compile_options(treesway_warnings INTERFACE -Wno-shorten-64-to-32)
  add_executable(treesway_web ${_ts_web_api})
  target_link_libraries(treesway_web PRIVATE treesway treesway_warnings)
  target_include_directories(treesway_web PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  set(_ts_exports
      _malloc _free _tsw_error _tsw_version _tsw_kernel_isa _tsw_presets _tsw_sim_new _tsw_sim_free
      _tsw_sim_step _tsw_sim_time _tsw_sim_dt _tsw_segment_count _tsw_leaf_count _tsw_pose_pack _tsw_pose_texels
      _tsw_leaf_flutter _tsw_rest_texels _tsw_bark_vertices _tsw_bark_vertex_count _tsw_bark_indices
      _tsw_bark_index_count _tsw_leaf_instances _tsw_leaf_model _tsw_leaf_model_count _tsw_tree_info
      _tsw_series _tsw_series_length _tsw_pose_hash _tsw_export_glb _tsw_export_obj
      _tsw_trunk_tip _tsw_beaufort_speed)
  list(JOIN _ts_exports "," _ts_exports_csv)
  target_link_options(treesway_web PRIVATE
    -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createTreeswayModule -sENVIRONMENT=web
    -sALLOW_MEMORY_GROWTH=1 -sINITIAL_MEMORY=64MB -sMAXIMUM_MEMORY=2GB
    "-sEXPORTED_FUNCTIONS=${_ts_exports_csv}"
    "-sEXPORTED_RUNTIME_METHODS=FS,UTF8ToString,stringToUTF8,lengthBytesUTF8"
    -sFILESYSTEM=1 -sNO_EXIT_RUNTIME=1 --no-entry)
  set_target_properties(treesway_web PROPERTIES SUFFIX ".js")
else()
  add_executable(treesway_web_hash ${_ts_web_api} ${CMAKE_CURRENT_SOURCE_DIR}/web/api/pose_hash_main.cpp)
  target_link_libraries(treesway_web_hash PRIVATE treesway treesway_warnings)
  target_include_directories(treesway_web_hash PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
endif()
