#pragma once
// The options of a command as one table: name, help (meaning, unit, syntax), default, how the
// option is given, and how it is set from its text form. The CLI registers its options from
// such a table, the Python module maps its keyword arguments through it and builds its
// docstrings from it, so names, help, defaults and parsing cannot drift apart.
//
// Values are set from text, the form the command line gives them: numbers as written (the
// shortest round-trip form keeps a double exact), lists comma separated, flags "true" or
// "false". The setters validate what they can and throw std::invalid_argument
// "<field> = <value> is invalid: <rule>" (platoon/common/validation.h).

#include <algorithm>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace platoon {

enum class OptionKind {
  kValue,       // one value: --name VALUE (the last one given counts)
  kFlag,        // --name alone; its text is "true" or "false"
  kRepeated,    // --name VALUE once per item, in order (each call of the setter adds one)
  kPositional,  // the command's positional argument; applied before every other option
};

// What a value is, for help texts (the setter parses it).
enum class ValueType { kText, kInteger, kReal };

struct OptionInfo {
  std::string name;   // snake_case: the Python keyword; the CLI writes '-' for '_'
  std::string group;  // section of --help ("Model", "Scenario", ...); empty: the command's own
  std::string help;   // meaning, unit and syntax
  OptionKind kind = OptionKind::kValue;
  // The default as --help shows it; "none" when the option has no value unless given, empty
  // when no default is shown (flags, options whose absence is described by the help).
  std::string default_text;
  ValueType type = ValueType::kText;
  // One value, not a list: where a caller can pass a list (Python), one is refused rather
  // than read as its single item (n=[5] is not 5). A typed option may still take a comma list
  // of its type (a ladder of N) when this is false.
  bool single = false;
};

template <typename Request>
class OptionTable {
 public:
  using Setter = std::function<void(Request&, std::string_view)>;
  struct Entry {
    OptionInfo info;
    Setter set;
  };

  OptionTable& Add(OptionInfo info, Setter set) {
    entries_.push_back({std::move(info), std::move(set)});
    return *this;
  }

  const std::vector<Entry>& entries() const { return entries_; }

  // The entry called `key` ('-' and '_' alike), or nullptr.
  const Entry* Find(std::string_view key) const {
    std::string k(key);
    std::replace(k.begin(), k.end(), '-', '_');
    for (const Entry& e : entries_) {
      if (e.info.name == k) return &e;
    }
    return nullptr;
  }

  // Sets `key` from `text`; an unknown key throws std::invalid_argument naming it and the
  // known ones.
  void Set(Request& request, std::string_view key, std::string_view text) const {
    const Entry* e = Find(key);
    if (!e) throw std::invalid_argument(UnknownMessage(key));
    e->set(request, text);
  }

  // "unknown option "<key>": the options are a, b, c".
  std::string UnknownMessage(std::string_view key) const {
    std::string text = "unknown option \"";
    text.append(key);
    text += "\": the options are ";
    for (std::size_t i = 0; i < entries_.size(); ++i) {
      if (i > 0) text += ", ";
      text += entries_[i].info.name;
    }
    return text;
  }

 private:
  std::vector<Entry> entries_;
};

}  // namespace platoon
