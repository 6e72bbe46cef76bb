# problems/images/: image files and videos. OpenCV's imgcodecs and videoio (GDAL, poppler, HDF5, FFmpeg behind
# them) are only in a module opened on the first image read or written (image_codecs.h), so that commands
# without images start without them; cellcal_images, the front that opens it, needs only OpenCV's core.
add_library(cellcal_image_codecs MODULE image_codecs_module.cc)
target_link_libraries(cellcal_image_codecs PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
add_library(cellcal_images image_codecs.cc)
target_include_directories(cellcal_images PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellcal_images PUBLIC opencv_core PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(cellcal_images cellcal_image_codecs)
target_compile_definitions(cellcal_images PRIVATE CELLCAL_CODECS_MODULE="$<TARGET_FILE:cellcal_image_codecs>")
