# Concrete problems built on the generic library. Each folder is one library target.
add_subdirectory(mesh)
add_subdirectory(isotropic)
add_subdirectory(elastodynamics)
add_subdirectory(render)
add_subdirectory(deform)
add_subdirectory(uv)
