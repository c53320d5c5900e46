#pragma once
// gantryd's log under systemd: when standard error is the journal's stream (JOURNAL_STREAM names its
// device and inode, systemd.exec(5)), each line goes to the journal natively through sd_journal_send
// (spdlog's systemd sink) with its fields: PRIORITY (warnings 4, errors 3, so `journalctl -p warning`
// finds them), SYSLOG_IDENTIFIER gantryd, MESSAGE, and CODE_FILE/CODE_LINE where known. Otherwise
// nullptr: the shared stderr logger (cli/run_tool.h) with its date, level and program.
#include <memory>

#include <spdlog/spdlog.h>

namespace gantry::daemon::cli {

// Whether standard error is the stream JOURNAL_STREAM names ("DEVICE:INODE").
bool stderr_is_journal();
std::shared_ptr<spdlog::logger> journal_logger(const char* tool);

}  // namespace gantry::daemon::cli
