#pragma once
/// The texts of the firmware's tables (the protocol table's message and signal names, units and
/// comments; the DTC table's names and conditions) are for the host: the DBC and docs
/// generators, the docs checks, reports and tests. The firmware itself reads only the tables'
/// numbers. So each text goes through table_text() in its row's constexpr constructor: with
/// WHEELLOAD_TABLE_TEXTS=0 (every MCU build: firmware/CMakeLists.txt) the row keeps "" instead,
/// decided at compile time, and no table string is linked into an MCU image; the tables stay
/// the ONE source of the texts and the numbers alike. (About 12 KiB of an M4F image:
/// docs/targets.md, "After the footprint mend".)
#ifndef WHEELLOAD_TABLE_TEXTS
#define WHEELLOAD_TABLE_TEXTS 1
#endif

namespace wheelload::protocol {

/// Whether the tables keep their texts in this build (host: yes; MCU: no, every text is "").
inline constexpr bool kTableTexts = WHEELLOAD_TABLE_TEXTS != 0;

/// `text` where the tables keep their texts, else "" (never null: a caller may print it).
constexpr const char* table_text(const char* text) { return kTableTexts ? text : ""; }

}  // namespace wheelload::protocol
