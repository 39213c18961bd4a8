# tests: every child folder with a CMakeLists.txt is a module.
pendant_add_children()
