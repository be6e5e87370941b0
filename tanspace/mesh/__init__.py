"""Meshes as scenes: loading OBJ and glTF (load), tangent frames (frames), the camera and
ray casting (camera), the re-bake into formula (9)'s frame (rebake), the generated
test meshes (testmeshes, write)."""
