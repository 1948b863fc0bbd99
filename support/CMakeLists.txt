# isd_support: the one place that writes output files and directories (temporary beside the
# target + fsync + rename, never following symlinks, never replacing what isd did not make), reads
# bounded input files, and owns the process-wide stop flag and signal handling. Every layer may use
# it; it uses nothing but the C++ standard library and POSIX. It also carries progress reports from
# long loops to whoever listens (progress.h).
isd_library(support SOURCES src/files.cpp src/interrupt.cpp src/nearest.cpp src/progress.cpp)
target_link_libraries(isd_support PUBLIC Threads::Threads PRIVATE isd_warnings)
