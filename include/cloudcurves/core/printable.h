#pragma once
// Text from a file, made safe to quote in a message: a malformed file can hold terminal escape
// sequences, and an error message must not replay them on the user's terminal.
#include <cstddef>
#include <string>
#include <string_view>

namespace cloudcurves {

// `text` with every byte that is not printable written as \xNN: control characters (below 0x20,
// 0x7f), C1 controls (U+0080-U+009F) and bytes that are not valid UTF-8. Printable ASCII and
// other valid UTF-8 pass unchanged.
std::string printable(std::string_view text);

// printable() of at most the first `max_bytes` bytes of `text`, in single quotes, with "..."
// after the quote when text was cut: how readers quote a token they refuse.
std::string quoted_text(std::string_view text, std::size_t max_bytes = 64);

}  // namespace cloudcurves
