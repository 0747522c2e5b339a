// Put first on the include path of the libraries that must not see MuJoCo (controller, hal,
// the simulated world's plain parameter headers, the scenario format and its evaluation):
// Debian installs MuJoCo's headers under /usr/include, where every target would find them,
// so a library's own CMake settings cannot keep them out. remedi_mujoco_free() in the top
// CMakeLists.txt adds this folder; any #include <mujoco/...> then stops the build here.
#error "this library must not include MuJoCo (DESIGN.md: only sim/ and what runs it see MuJoCo)"
