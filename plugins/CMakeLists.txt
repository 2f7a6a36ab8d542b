# One folder per family; each is one plugin library with its tests beside it.
add_subdirectory(util)
add_subdirectory(ardrone)
add_subdirectory(sim)
add_subdirectory(io)
add_subdirectory(vision)
add_subdirectory(trackers)
add_subdirectory(predict)
add_subdirectory(eval)
