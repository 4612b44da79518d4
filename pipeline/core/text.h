// Text that reaches JSON, logs and files is valid UTF-8 (nlohmann::json refuses anything else,
// and a refusal mid-report would end the job). Names read from meshes are UTF-8 when they are
// valid UTF-8, else Latin-1, which CAD exports write every day (`solid Geh\xe4use`); bytes of
// unknown meaning quoted in an error message are escaped.
#pragma once

#include <string>
#include <string_view>

namespace meshprep {

// Well-formed UTF-8 (no overlong forms, no surrogates, nothing above U+10FFFF).
bool is_valid_utf8(std::string_view s);

// `s` when it is valid UTF-8, else every byte read as Latin-1 (ISO 8859-1) and written as
// UTF-8: "Geh\xe4use" becomes "Gehäuse". *converted (when given) says whether it was.
std::string utf8_or_latin1(std::string_view s, bool* converted = nullptr);

// `s` with its valid UTF-8 sequences kept and every other byte written as the four characters
// \xNN: for messages that quote bytes of unknown encoding (file content, file names).
std::string escape_invalid_utf8(std::string_view s);

// Appends byte c as the four characters \xNN (upper-case hex), the one escape of bytes that
// cannot be shown.
void append_escaped_byte(std::string& out, unsigned char c);

}  // namespace meshprep
