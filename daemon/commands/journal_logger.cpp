#include "journal_logger.h"

#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>

#include <spdlog/sinks/systemd_sink.h>

namespace gantry::daemon::cli {

bool stderr_is_journal() {
  const char* v = std::getenv("JOURNAL_STREAM");
  if (!v) return false;
  unsigned long long dev = 0, ino = 0;
  char tail = 0;
  if (std::sscanf(v, "%llu:%llu%c", &dev, &ino, &tail) != 2) return false;
  struct stat st {};
  return ::fstat(2, &st) == 0 && static_cast<unsigned long long>(st.st_dev) == dev && static_cast<unsigned long long>(st.st_ino) == ino;
}

std::shared_ptr<spdlog::logger> journal_logger(const char* tool) {
  if (!stderr_is_journal()) return nullptr;
  // The journal stamps time and identifier itself: the message alone.
  auto logger = std::make_shared<spdlog::logger>(tool, std::make_shared<spdlog::sinks::systemd_sink_mt>(tool, false));
  logger->set_pattern("%v");
  return logger;
}

}  // namespace gantry::daemon::cli
