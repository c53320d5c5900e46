#pragma once
// The one input layer for every file the tools read (docs/reliability.md): the path must name a
// regular file, refused before it is opened when it is missing, a directory, a FIFO, a socket or a
// device (so an open never blocks and nothing unbounded is read), of at most the format's size limit.
// JSON is parsed with a nesting limit (checked while parsing, so an error message never echoes a value
// nested 150,000 deep) and every parse or range error (1e400) becomes an InputError naming the file
// and the byte.
#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace brdf {

// Size limits of the formats [bytes].
inline constexpr std::uint64_t kMaxJsonBytes = 64ull << 20;      // configs, DIRS.json, SAMPLES.json, NBRDF
inline constexpr std::uint64_t kMaxModelBytes = 64ull << 30;     // model files (memory-mapped)
inline constexpr int kMaxJsonDepth = 64;

// The size of a regular file of at most max_bytes; InputError naming `what` and the path otherwise.
std::uint64_t check_input_file(const std::filesystem::path& path, std::uint64_t max_bytes, const std::string& what);
// The whole of such a file.
std::string read_input_file(const std::filesystem::path& path, std::uint64_t max_bytes, const std::string& what);
// The same checks and limits for a file this process only shows, never computes from (a service
// reading back its own report.json): not noted as an input, so a later run may replace it.
std::string read_file_unnoted(const std::filesystem::path& path, std::uint64_t max_bytes, const std::string& what);
nlohmann::json read_json_for_display(const std::filesystem::path& path, const std::string& what);
// Its first `bytes` bytes (fewer if it is shorter); the file is checked as above.
std::string read_input_prefix(const std::filesystem::path& path, std::size_t bytes, const std::string& what,
                              std::uint64_t max_bytes = kMaxModelBytes);
// A JSON document of such a file, nested at most max_depth deep.
nlohmann::json read_json_input(const std::filesystem::path& path, const std::string& what,
                               std::uint64_t max_bytes = kMaxJsonBytes, int max_depth = kMaxJsonDepth);
// The same for a document in memory (`where` names it in messages).
nlohmann::json parse_json_input(const std::string& text, const std::string& where, int max_depth = kMaxJsonDepth);

// A value as an error message shows it: its JSON text, cut to 60 characters.
std::string json_excerpt(const nlohmann::json& v);

}  // namespace brdf
