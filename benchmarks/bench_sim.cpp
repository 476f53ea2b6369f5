// Street simulator speed: one stereo frame (both views rendered with the z-buffer, the left
// view's ids and depth, sensor model, labels) at 1241 x 376 on one core, per scenario.
// Baselines in the same program: the same frame with culling off (every primitive of the whole
// street tested over every image row, no back-face or frustum culling), and a plain fill of the
// same buffers followed by the sensor model (the cost floor of any renderer with this output).
// Counter fps = stereo frames per second.

#include <mlpslam/sim/sequence.hpp>

#include <benchmark/benchmark.h>

namespace {

using namespace mlpslam;

constexpr std::size_t kFrames = 200;  // a 20 s sequence; benchmarks cycle through its frames

void render_frames(benchmark::State& state, sim::Scenario scenario, bool culling) {
    sim::SimConfig c;
    c.scenario = scenario, c.seed = 1, c.frames = kFrames;
    c.raster.culling = culling;
    sim::StereoSimulator simulator(c);
    sim::SimFrame frame;
    std::size_t f = 0;
    for (auto _ : state) {
        simulator.render(f, frame);
        benchmark::DoNotOptimize(frame.left.data());
        benchmark::ClobberMemory();
        f = (f + 7) % kFrames;
    }
    state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_SimStereoFrame_parked(benchmark::State& s) { render_frames(s, sim::Scenario::Parked, true); }
void BM_SimStereoFrame_highway(benchmark::State& s) { render_frames(s, sim::Scenario::Highway, true); }
void BM_SimStereoFrame_junction(benchmark::State& s) { render_frames(s, sim::Scenario::Junction, true); }
void BM_SimStereoFrame_static(benchmark::State& s) { render_frames(s, sim::Scenario::Static, true); }
void BM_SimStereoFrame_parked_no_culling(benchmark::State& s) { render_frames(s, sim::Scenario::Parked, false); }

void BM_FillAndSensor(benchmark::State& state) {
    const StereoCamera cam = sim::kitti_like_camera();
    sim::RenderTarget left, right;
    sim::SensorModel sensor;
    std::vector<std::uint8_t> out_left, out_right;
    std::size_t f = 0;
    for (auto _ : state) {
        left.clear(cam.width_px, cam.height_px, 100);
        right.clear(cam.width_px, cam.height_px, 100);
        Rng noise(++f);
        sensor.expose(left.radiance, left.width, left.height, 1.0, 0.15, noise, out_left);
        sensor.expose(right.radiance, right.width, right.height, 1.0, 0.15, noise, out_right);
        benchmark::DoNotOptimize(out_left.data());
        benchmark::DoNotOptimize(out_right.data());
        benchmark::ClobberMemory();
    }
    state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_SimStereoFrame_parked)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimStereoFrame_highway)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimStereoFrame_junction)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimStereoFrame_static)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimStereoFrame_parked_no_culling)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_FillAndSensor)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
