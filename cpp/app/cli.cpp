#include "app/cli.hpp"

#include "common/quote.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "app/commands/commands.hpp"
#include "app/config.hpp"

namespace quadctl::cli {

void refuse(const std::string& what) { throw UsageError(what); }

double number(const std::string& option, const std::string& text) {
  double x = 0.0;
  if (!parse_decimal(text, x))
    refuse(option + ": expected a number, got " + quoted(text) + " (decimal notation, finite)");
  return x;
}

long whole_number(const std::string& option, const std::string& text, double lo, double hi,
                  const std::string& expected) {
  const double x = number(option, text);
  if (x != std::floor(x) || x < lo || x > hi)
    refuse(option + ": expected " + (expected.empty() ? std::string("a whole number") : expected) + ", got " +
           quoted(text));
  return static_cast<long>(x);
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  for (std::size_t a = 0;;) {
    const std::size_t b = text.find(sep, a);
    parts.push_back(text.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) return parts;
    a = b + 1;
  }
}

std::pair<std::string, std::string> two_parts(const std::string& option, const std::string& text, char sep,
                                              const char* form) {
  const auto at = text.find(sep);
  if (at == std::string::npos) refuse(option + ": expected " + form + ", got " + quoted(text));
  return {text.substr(0, at), text.substr(at + 1)};
}

double duration(const std::string& option, const std::string& text) {
  const double s = number(option, text);
  if (s < 0 || s > 1e7) refuse(option + " must be in [0, 1e7] s");
  return s;
}

double suspended_height(const std::string& option, const std::string& text) {
  const double h = number(option, text);
  if (h < 0.4 || h > 5.0) refuse(option + " must be in [0.4, 5] m (the legs must hang free)");
  return h;
}

CLI::Option* add_text(CLI::App& app, const std::string& name, std::string& out, const std::string& type,
                      const std::string& help) {
  return app
      .add_option_function<std::string>(
          name,
          [name, type, &out](const std::string& v) {
            if (v.empty()) refuse(name + ": an empty " + type + " (give one, or leave the option out)");
            out = v;
          },
          help)
      ->type_name(type);
}

CLI::Option* add_number(CLI::App& app, const std::string& name, double& out, const std::string& type,
                        const std::string& help) {
  return app
      .add_option_function<std::string>(
          name, [name, &out](const std::string& v) { out = number(name, v); }, help)
      ->type_name(type);
}

CLI::Option* add_each(CLI::App& app, const std::string& name, std::function<void(const std::string&)> each,
                      const std::string& type, const std::string& help) {
  return app.add_option(name, help)
      ->type_name(type)
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->each(std::move(each));
}

namespace {

// "--robot-ip is an option of go1-low, go1-high, not of sim" when the unexpected `arg` is an
// option of other subcommands of the same group (the controller commands; emulate-go1 is a test
// fixture of its own); "" otherwise.
std::string home_of(const CLI::App& app, const CLI::App& sub, const std::string& arg) {
  const std::string name = arg.substr(0, arg.find('='));
  if (name.rfind("--", 0) != 0) return "";
  std::string homes;
  for (const CLI::App* other : app.get_subcommands([](const CLI::App*) { return true; }))
    if (other->get_group() == sub.get_group() && other->get_option_no_throw(name) != nullptr)
      homes += (homes.empty() ? "" : ", ") + other->get_name();
  return homes.empty() ? "" : name + " is an option of " + homes + ", not of " + sub.get_name();
}

}  // namespace

// The file a name would open, as an absolute path with every symbolic link followed (a dangling
// one's target too) and ".", ".." resolved: two spellings of one file that does not exist yet
// resolve alike.
namespace {

std::filesystem::path resolved(const std::string& name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p = fs::absolute(name, ec);
  for (int depth = 0; depth < 40 && fs::is_symlink(fs::symlink_status(p, ec)); ++depth) {
    const fs::path target = fs::read_symlink(p, ec);
    if (ec) break;
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  return fs::weakly_canonical(p, ec);
}

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ea, eb, e;
  if (std::filesystem::exists(a, ea) && std::filesystem::exists(b, eb))
    return std::filesystem::equivalent(a, b, e);
  return resolved(a) == resolved(b);
}

int parse(CLI::App& app, int argc, char** argv) {
  std::string what;
  try {
    app.parse(argc, argv);
    return -1;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    what = e.what();
  } catch (const UsageError& e) {  // a value read by an option's callback
    what = e.what();
  }
  const std::vector<CLI::App*> chosen = app.get_subcommands();
  std::string command = "quadctl";
  if (chosen.empty() && argc > 1 && argv[1][0] != '-') {
    std::string names;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      names += (names.empty() ? "" : ", ") + sub->get_name();
    what = std::string("unknown command '") + argv[1] + "' (expected " + names + ")";
  }
  for (const CLI::App* sub : chosen) {
    command += " " + sub->get_name();
    for (const std::string& extra : sub->remaining())
      if (const std::string home = home_of(app, *sub, extra); !home.empty()) what = home;
  }
  std::fprintf(stderr, "%s: %s\n(%s --help for the options)\n", command.c_str(), what.c_str(),
               command.c_str());
  return 2;
}

int run_command(const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {  // UsageError or a start-up failure: nothing ran
    std::fprintf(stderr, "quadctl: %s\n", e.what());
    return 2;
  }
}

}  // namespace quadctl::cli

namespace quadctl {

namespace {

// `text` broken into lines of at most `width` characters at spaces.
std::string wrap(const std::string& text, std::size_t width) {
  std::string out, line;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(start, end - start);
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out += line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    start = end + 1;
  }
  return out + line;
}

constexpr std::size_t kNameColumn = 30, kHelpWidth = 100;

// CLI11's help with the descriptions wrapped to the terminal's usual width.
class WrappingFormatter : public CLI::Formatter {
 public:
  WrappingFormatter() { column_width(kNameColumn); }
  std::string make_option_desc(const CLI::Option* opt) const override {
    return wrap(CLI::Formatter::make_option_desc(opt), kHelpWidth - kNameColumn);
  }
  std::string make_description(const CLI::App* app) const override {
    return wrap(app->get_description(), kHelpWidth) + "\n";
  }
  std::string make_subcommand(const CLI::App* sub) const override {
    std::stringstream out;
    // the list of subcommands shows each one's first sentence; its own --help the whole text
    const std::string& text = sub->get_description();
    const std::size_t end = text.find(". ");
    CLI::detail::format_help(
        out, sub->get_name(),
        wrap(end == std::string::npos ? text : text.substr(0, end + 1), kHelpWidth - kNameColumn),
        kNameColumn);
    return out.str();
  }
};

}  // namespace

std::shared_ptr<CLI::Formatter> help_formatter() { return std::make_shared<WrappingFormatter>(); }

CLI::App* add_subcommand(CLI::App& app, const std::string& name, const std::string& description) {
  CLI::App* sub = app.add_subcommand(name, description);
  sub->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);  // a later one wins
  return sub;
}

}  // namespace quadctl
