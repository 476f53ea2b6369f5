// mlpslam data check FILE [--json]: reads a labelled CSV and prints its counts.

#include "mlpslam/cli.hpp"

#include <mlpslam/io/labelled_csv.hpp>

#include <map>
#include <ostream>

namespace mlpslam::cli {
namespace {

struct DataCheckOptions {
    std::string file;
    bool json = false;
};

void data_check(Context& context, const DataCheckOptions& options) {
    const LabelledDataset ds = read_labelled_csv(options.file);
    std::size_t dynamic = 0;
    for (const auto& r : ds.rows) dynamic += r.label == kDynamicClass;
    const std::size_t statics = ds.size() - dynamic;
    std::map<int, std::size_t> frames;
    for (const auto& r : ds.rows) ++frames[r.id2];
    if (options.json) {
        print_json(context, {{"file", options.file},
                             {"rows", ds.size()},
                             {"static", statics},
                             {"dynamic", dynamic},
                             {"frames", frames.size()},
                             {"extra_columns", ds.extra_columns}});
        return;
    }
    context.out << options.file << ": " << ds.size() << " rows, " << statics << " static, " << dynamic
                << " dynamic, " << frames.size() << " distinct frames (id2)\n";
    if (!ds.extra_columns.empty()) {
        context.out << "extra columns:";
        for (const auto& c : ds.extra_columns) context.out << ' ' << c;
        context.out << '\n';
    }
}

const Register data_command{"data", [](CLI::App& app, Context& context) {
    auto* data = app.add_subcommand("data", "Inspect labelled feature-point CSV files");
    data->require_subcommand(1);
    auto options = std::make_shared<DataCheckOptions>();
    auto* check = data->add_subcommand("check", "Validate a labelled CSV and print its class counts");
    check->add_option("file", options->file, "Labelled CSV (u1,v1,z1,id1,u2,v2,id2,class,e_I,e_Re,e_D[,...])")
        ->required();
    check->add_flag("--json", options->json, "Print one JSON object");
    check->callback([&context, options] { data_check(context, *options); });
}};

}  // namespace
}  // namespace mlpslam::cli
