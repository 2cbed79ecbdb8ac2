add_subdirectory(fri)
