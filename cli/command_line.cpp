// The gpurt command line (see command_line.hpp and docs/cli.md).
#include "command_line.hpp"

#include "arguments.hpp"

#include "gpurt/config.hpp"
#include "gpurt/error.hpp"

#include <CLI/CLI.hpp>

#include <sstream>
#include <vector>

namespace gpurt::cli {

namespace {

bool is_decimal(const std::string& s) { return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos; }

/// "-3", "-0.5": a negative number given as a value, not an option.
bool is_negative_number(const std::string& s) {
    return s.size() > 1 && s[0] == '-' && s.find_first_not_of("0123456789.", 1) == std::string::npos;
}

bool looks_like_option(const std::string& s) {
    return s.size() > 1 && s[0] == '-' && s != "--" && !is_negative_number(s);
}

/// Every name of `cmd`'s options as written on the command line ("--size", "-o").
std::vector<std::string> option_names(const CLI::App& cmd) {
    std::vector<std::string> names;
    for (const CLI::Option* o : cmd.get_options()) {
        for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
        for (const std::string& s : o->get_snames()) names.push_back("-" + s);
    }
    return names;
}

bool has_option(const CLI::App& cmd, const std::string& name) {
    for (const std::string& n : option_names(cmd))
        if (n == name) return true;
    return false;
}

/// A hint for a name other renderers use, where gpurt has another way; "" where none.
std::string hint(const CLI::App& cmd, const std::string& bare, const std::string& value) {
    const std::string n = cmd.get_name();
    const bool number = is_decimal(value);
    if (n == "render") {
        if (bare == "samples" || bare == "aa" || bare == "antialias" || bare == "antialiasing" ||
            bare == "samples-per-pixel" || bare == "s") {
            return "did you mean --spp " + (number ? value : "N") + "? (samples per pixel, a square: 1, 4, 9, ...)";
        }
        if (bare == "camera" || bare == "from" || bare == "position" || bare == "pos" || bare == "origin")
            return "did you mean --eye X,Y,Z?";
        if (bare == "lookat" || bare == "look" || bare == "target" || bare == "at" || bare == "to")
            return "did you mean --look-at X,Y,Z?";
        if (bare == "fovy" || bare == "field-of-view" || bare == "angle") return "did you mean --fov DEG?";
        if (bare == "width" || bare == "w") return "did you mean --size " + (number ? value : "WIDTH") + "xHEIGHT?";
        if (bare == "height") return "did you mean --size WIDTHx" + (number ? value : "HEIGHT") + "?";
        if (bare == "resolution" || bare == "res" || bare == "geometry") return "did you mean --size WxH?";
        if (bare == "output-file" || bare == "out" || bare == "outfile" || bare == "output_file" ||
            bare == "output-path" || bare == "image") {
            return "did you mean -o/--output?";
        }
        if (bare == "gpu" || bare == "cpu" || bare == "cuda") {
            return "did you mean --device " + std::string(bare == "cpu" ? "cpu" : "gpu") + "?";
        }
        if (bare == "max-depth" || bare == "bounces" || bare == "maxdepth" || bare == "recursion") {
            return "did you mean --depth?";
        }
        if (bare == "jobs" || bare == "j" || bare == "nthreads" || bare == "cores") return "did you mean --threads?";
        if (bare == "bvh" || bare == "no-bvh") return "did you mean --accel bvh or --accel none?";
    }
    if (n == "bench") {
        if (bare == "depth") return "did you mean --max-depth?";
        if (bare == "width" || bare == "height" || bare == "resolution")
            return "did you mean --size N? (bench frames are N x N)";
        if (bare == "cpu") return "did you mean --no-gpu?";
        if (bare == "jobs" || bare == "j") return "did you mean --threads?";
    }
    return {};
}

/// The one line for an option `word` that `cmd` does not have (`next`: the word after it).
std::string unknown_option(const CLI::App& app, const CLI::App& cmd, const std::string& word, const std::string& next) {
    const std::size_t eq = word.find('=');
    const std::string name = word.substr(0, eq);
    const std::string value = eq == std::string::npos ? next : word.substr(eq + 1);
    const bool top = &cmd == &app;
    const std::string see = " (see gpurt " + (top ? std::string() : cmd.get_name() + " ") + "--help)";
    std::string msg = "unknown option " + name + (top ? std::string() : " of gpurt " + cmd.get_name());
    const std::size_t letters = name.find_first_not_of('-');
    const std::string bare = letters == std::string::npos ? std::string() : name.substr(letters);
    const std::string h = hint(cmd, bare, value);
    if (!h.empty()) return msg + "; " + h + see;
    const std::string near = closest(name, option_names(cmd));
    if (!near.empty()) return msg + "; did you mean " + near + "?" + see;
    for (const CLI::App* other : app.get_subcommands({})) {
        if (other == &cmd || !has_option(*other, name)) continue;
        if (top) {
            return msg + "; " + name + " is an option of gpurt " + other->get_name() +
                   ": write it after the command (gpurt " + other->get_name() + " ... " + name + ")" + see;
        }
        return msg + "; " + name + " is an option of gpurt " + other->get_name() + see;
    }
    return msg + see;
}

std::vector<std::string> command_names(const CLI::App& app) {
    std::vector<std::string> names;
    for (const CLI::App* c : app.get_subcommands({})) names.push_back(c->get_name());
    return names;
}

/// The one line for the words CLI11 could not place (`rest`, in the order given) in `cmd`
/// (the app itself where no command was recognised); "" where there are none.
std::string unplaced(const CLI::App& app, const CLI::App& cmd, const std::vector<std::string>& rest) {
    // The first word explains best: an unknown command or option is usually followed by words
    // that belong to it.
    if (rest.empty()) return {};
    const std::string& w = rest.front();
    if (looks_like_option(w)) return unknown_option(app, cmd, w, rest.size() > 1 ? rest[1] : "");
    if (&cmd == &app) {
        const std::vector<std::string> names = command_names(app);
        std::string msg = "unknown command '" + w + "'";
        const std::string near = closest(w, names);
        if (!near.empty()) msg += "; did you mean " + near + "?";
        return msg + " (the commands are " + join_or(names) + "; see gpurt --help)";
    }
    if (cmd.get_name() == "render") {
        return "unexpected argument '" + w + "': render takes one SCENE file (see gpurt render --help)";
    }
    return "unexpected argument '" + w + "': " + cmd.get_name() + " takes no file arguments (see gpurt " +
           cmd.get_name() + " --help)";
}

/// What option `name` of `cmd` allows, as its check words it ("expected a whole decimal
/// number 0..16"); "" where it has no check.
std::string allowed(CLI::App& cmd, const std::string& name) {
    CLI::Option* opt = cmd.get_option_no_throw(name);
    if (opt == nullptr) return {};
    CLI::Validator* check = nullptr;
    try {
        check = opt->get_validator(0);
    } catch (const CLI::OptionNotFound&) { return {}; }
    std::string empty;
    const std::string msg = (*check)(empty);
    return msg.substr(0, msg.find(", got '"));
}

/// CLI11's own messages for the errors that it finds itself, reworded to name the option and
/// what it allows.
std::string reworded(CLI::App& cmd, const CLI::ParseError& e) {
    const std::string msg = e.what();
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) != nullptr) {
        const std::string name = msg.substr(0, msg.find(':'));
        if (msg.find("At Most") != std::string::npos) return name + " is given more than once; give it once";
        if (msg.find("missing") != std::string::npos || msg.find("At least") != std::string::npos) {
            const std::string what = allowed(cmd, name);
            return name + " needs a value" + (what.empty() ? std::string() : ": " + what);
        }
    }
    if (dynamic_cast<const CLI::ConversionError*>(&e) != nullptr) {
        const std::string head = "Could not convert: ";
        if (msg.compare(0, head.size(), head) == 0) {
            const std::size_t eq = msg.find(" = ", head.size());
            const std::string name = msg.substr(head.size(), eq - head.size());
            const std::string value = eq == std::string::npos ? std::string() : msg.substr(eq + 3);
            const CLI::Option* opt = cmd.get_option_no_throw(name);
            if (opt != nullptr && opt->get_expected_max() == 0) {
                return name + " is a flag: it takes no value (or true or false), got '" + value + "'";
            }
            return name + ": cannot read '" + value + "'";
        }
    }
    return msg;
}

}  // namespace

CommandLine parse_command_line(int argc, const char* const* argv, const std::function<std::string()>& version_text) {
    CommandLine result;
    CLI::App app{"gpurt " GPURT_VERSION_STRING ": a Whitted ray tracer for the CPU and, built with CUDA, the GPU",
                 "gpurt"};
    app.set_version_flag("--version", version_text,
                         "Print the version, whether CUDA is built in and whether a GPU is usable now, then exit");
    app.require_subcommand(1);
    app.footer(
        "Run 'gpurt COMMAND --help' for the options of a command.\n"
        "Exit status: 0 success; 1 I/O failure, CUDA error or no usable GPU for --device gpu;\n"
        "2 bad scene file or bad arguments; 130 / 143 interrupted by SIGINT / SIGTERM. See docs/cli.md.");

    CLI::App* render = add_render_command(app, result.render);
#if defined(GPURT_CLI_HAS_BENCH)
    CLI::App* bench = add_bench_command(app, result.bench);
#else
    CLI::App* bench = nullptr;
#endif
    CLI::App* devices = app.add_subcommand(
        "devices", "List the GPUs this gpurt can use: name, memory, compute capability; or why none is usable");
    devices->footer("Exit status: 0 (also where no GPU is usable: the list says why). See docs/cli.md.");

    if (argc <= 1) {
        GPURT_THROW(UsageError, "a command is required: " + join_or(command_names(app)) + " (see gpurt --help)");
    }
    // -h is --help; "-h 480" is someone asking for a height.
    for (int i = 1; i + 1 < argc; ++i) {
        if (std::string(argv[i]) == "-h" && is_decimal(argv[i + 1])) {
            GPURT_THROW(UsageError,
                        "-h is --help; for the image size write --size WIDTHxHEIGHT (see gpurt render --help)");
        }
    }

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
            std::ostringstream out, err;
            app.exit(e, out, err);  // --help, --version
            result.printed = out.str();
            return result;
        }
        // The command CLI11 got to, if any: its unknown words explain most errors best.
        CLI::App* cmd = &app;
        for (CLI::App* c : app.get_subcommands({}))
            if (c->parsed()) cmd = c;
        std::string line = unplaced(app, app, app.remaining(false));
        if (line.empty() && cmd != &app) line = unplaced(app, *cmd, cmd->remaining(false));
        if (line.empty()) {
            line = reworded(*cmd, e);
            line += cmd == &app ? " (see gpurt --help)" : " (see gpurt " + cmd->get_name() + " --help)";
        }
        GPURT_THROW(UsageError, line);
    }
    if (render->parsed()) result.command = CommandLine::Command::render;
    if (bench && bench->parsed()) result.command = CommandLine::Command::bench;
    if (devices->parsed()) result.command = CommandLine::Command::devices;
    return result;
}

}  // namespace gpurt::cli
