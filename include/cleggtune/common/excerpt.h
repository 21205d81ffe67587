// Quoting text that came from a file in a message: bounded and printable.
// An error about a 256 MiB line, a binary cell or a hostile name quotes at
// most the first `max_bytes` bytes of it, with control characters (C0, DEL,
// C1) and bytes that are not UTF-8 escaped, so that a message is one short
// line that cannot move the terminal's cursor or inject lines into a log.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace cleggtune {

// The longest excerpt of input text a message quotes.
inline constexpr std::size_t kMessageExcerptBytes = 60;

// `text` in single quotes, escaped (\n, \r, \t, \\, \', and \xNN for the
// other control bytes and bytes that are not valid UTF-8), cut after
// `max_bytes` bytes of the input with "..." and the total size:
// 'abc...' (268435456 bytes).
std::string QuoteExcerpt(std::string_view text, std::size_t max_bytes = kMessageExcerptBytes);

// The same without quotes and without the size note: the escaped bytes only
// (for names printed inside other text).
std::string EscapeForMessage(std::string_view text, std::size_t max_bytes = kMessageExcerptBytes);

// Only the control characters and bytes that are not UTF-8 escaped (quotes
// and backslashes kept), uncut: text from a user that a file keeps on one
// line, e.g. a path in a YAML or CSV comment.
std::string EscapeControlCharacters(std::string_view text);

}  // namespace cleggtune
