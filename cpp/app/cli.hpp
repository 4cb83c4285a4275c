// The command line of every subcommand, declared with CLI11 (Debian's libcli11-dev): help,
// arity, repeatable options and subcommands are CLI11's; the values are read here, strictly (a
// number in decimal notation and finite, as the config file's are), with messages that name the
// option. Any problem is a UsageError: a message on stderr and exit status 2.
#pragma once

#include <CLI/CLI.hpp>

#include <array>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace quadctl::cli {

// A refused command line (exit 2).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
[[noreturn]] void refuse(const std::string& what);

// `text` as a number (parse_decimal, app/config.hpp), else a UsageError naming `option`.
double number(const std::string& option, const std::string& text);
// A whole number in [lo, hi], else a UsageError with `expected` (default: "a whole number").
long whole_number(const std::string& option, const std::string& text, double lo, double hi,
                  const std::string& expected = "");

// `text` cut at every `sep` ("a,b,c" -> a, b, c; "" -> one empty part).
std::vector<std::string> split(const std::string& text, char sep);
// "A<sep>B" cut at the first `sep`, else a UsageError "<option>: expected <form>, got '<text>'".
std::pair<std::string, std::string> two_parts(const std::string& option, const std::string& text, char sep,
                                              const char* form);
// The values two commands share (sim and emulate-go1): --duration [s], in [0, 1e7], and
// --suspended-height [m], in [0.4, 5] (the legs must hang free).
// Whether two file names are one file: the same inode when both exist (hard links), else the
// same absolute path with symbolic links (a dangling one's too), "." and ".." resolved, so that
// "./y" and "y", or a link and its target, are one file before it exists.
bool same_file(const std::string& a, const std::string& b);

double duration(const std::string& option, const std::string& text);
double suspended_height(const std::string& option, const std::string& text);

// Options whose value is read by the functions above. `each` options are repeatable; the others
// may be given once. add_text refuses an empty value (--log '' is a mistake, not "no log").
CLI::Option* add_text(CLI::App& app, const std::string& name, std::string& out, const std::string& type,
                      const std::string& help);
CLI::Option* add_number(CLI::App& app, const std::string& name, double& out, const std::string& type,
                        const std::string& help);
// N numbers after the option, e.g. --velocity VX VY WZ; `given` is set when it is there.
template <std::size_t N>
CLI::Option* add_numbers(CLI::App& app, const std::string& name, std::array<double, N>& out, bool& given,
                         const std::string& type, const std::string& help) {
  return app
      .add_option_function<std::vector<std::string>>(
          name,
          [name, &out, &given](const std::vector<std::string>& v) {
            if (v.size() != N)
              refuse(name + ": expected " + std::to_string(N) + " numbers, got " + std::to_string(v.size()));
            for (std::size_t i = 0; i < N; ++i) out[i] = number(name, v[i]);
            given = true;
          },
          help)
      ->expected(static_cast<int>(N))
      ->allow_extra_args(false)
      ->type_name(type);
}
CLI::Option* add_each(CLI::App& app, const std::string& name, std::function<void(const std::string&)> each,
                      const std::string& type, const std::string& help);
// An option whose value `read(name, text)` returns (or refuses), e.g. a port:
//   add_value(app, "--port", port, [](auto& n, auto& t) { return whole_number(n, t, 1, 65535); }, "P", ...)
template <class T, class Read>
CLI::Option* add_value(CLI::App& app, const std::string& name, T& out, Read read, const std::string& type,
                       const std::string& help) {
  return app
      .add_option_function<std::string>(
          name, [name, &out, read](const std::string& v) { out = static_cast<T>(read(name, v)); }, help)
      ->type_name(type);
}

// Parses the command line. Returns -1 to go on, or the exit status: 0 after --help, 2 after a
// refusal (the message on stderr, with the option's home when another subcommand has it).
int parse(CLI::App& app, int argc, char** argv);

// Runs `body` (the chosen command); a UsageError is exit 2, any other exception exit 2 too, both
// with the message on stderr as "quadctl: <what>".
int run_command(const std::function<int()>& body);

}  // namespace quadctl::cli
