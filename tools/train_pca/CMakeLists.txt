# hybridloc-train-pca: trains the PCA-SIFT eigenspace (data/pca_sift/eigenspace.bin) from texture pictures.
add_executable(hybridloc-train-pca main.cpp)
target_link_libraries(hybridloc-train-pca PRIVATE hybridloc_host_sim hybridloc_warnings)
