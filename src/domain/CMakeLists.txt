# Layer 2: particle storage, the box, the cell hierarchy. No physics.
add_library(kestrel_domain STATIC
  particles.cpp
  top_level_grid.cpp
  cell_tree.cpp
  octree.cpp)
target_link_libraries(kestrel_domain PUBLIC kestrel_core TBB::tbb)
