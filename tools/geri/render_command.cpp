#include "commands.h"
#include "interrupt.h"
#include "progress.h"

#include "geri/core/error.h"
#include "geri/imageio/image_io.h"
#include "geri/imageio/textures.h"
#include "geri/renderer/render.h"
#include "geri/scene/frame.h"
#include "geri/scene/load_scene.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <regex>


namespace geri::cli {

namespace {

struct RenderArguments {
  std::string scene;
  std::string output;
  std::string preview;
  std::optional<int> spp, threads;
  std::optional<uint64_t> seed;
  std::string resolution;
  std::string pixelType;
  std::optional<int> frame, frameStep;
  std::string frames;
  bool resume = false;
  bool strict = false;
  bool quiet = false;
};

void applyOverrides(const RenderArguments& args, Scene& scene) {
  RenderSettings& r = scene.render;
  if (!args.output.empty()) r.output = args.output;
  if (!args.preview.empty()) r.preview = args.preview;
  if (args.spp) r.spp = *args.spp;
  if (args.seed) r.seed = *args.seed;
  if (!args.resolution.empty()) {
    std::smatch m;
    if (!std::regex_match(args.resolution, m, std::regex("([0-9]{1,5})x([0-9]{1,5})")))
      throw InputError({"--resolution", 0, 0, ""}, "\"" + args.resolution + "\" is not WIDTHxHEIGHT (e.g. 1920x1080)");
    const int w = std::stoi(m[1]), h = std::stoi(m[2]);
    if (w < 1 || h < 1 || w > 32768 || h > 32768 || int64_t(w) * h > (int64_t(1) << 28))
      throw InputError({"--resolution", 0, 0, ""}, "\"" + args.resolution +
                                                        "\" is out of range; expected 1 to 32768 per side, at most 2^28 pixels");
    r.width = w;
    r.height = h;
  }
  if (args.pixelType == "half") r.pixelType = ExrPixelType::Half;
  if (args.pixelType == "float") r.pixelType = ExrPixelType::Float;
  if (args.frame) r.frames.start = r.frames.end = *args.frame;
  if (!args.frames.empty()) {
    std::smatch m;
    if (!std::regex_match(args.frames, m, std::regex("([0-9]{1,7})(?:-([0-9]{1,7}))?")))
      throw InputError({"--frames", 0, 0, ""}, "\"" + args.frames + "\" is not a frame range FIRST-LAST (e.g. 10-20) or a frame");
    r.frames.start = std::stoi(m[1]);
    r.frames.end = m[2].matched ? std::stoi(m[2]) : r.frames.start;
    if (r.frames.end < r.frames.start)
      throw InputError({"--frames", 0, 0, ""}, "\"" + args.frames + "\" ends before it starts; expected FIRST ≤ LAST");
  }
  if (args.frameStep) r.frames.step = *args.frameStep;
}

// Several frames need a frame-number pattern in each file name, or they would overwrite each other.
void checkFramePatterns(const Scene& scene) {
  const RenderSettings& r = scene.render;
  if (r.frames.count() <= 1) return;
  auto check = [&](const std::string& path, const char* what) {
    if (!path.empty() && !hasFramePattern(path))
      throw InputError({scene.file, 0, 0, what}, "\"" + path + "\" has no frame-number pattern, but " +
                                                     std::to_string(r.frames.count()) +
                                                     " frames are to be rendered; put #### (or %04d) in the file name");
  };
  check(r.output, "render.output");
  check(r.preview, "render.preview");
}

// The exit of an interrupted render: 128 + the signal, as a shell reports a process it ended.
int interrupted(int sig, size_t framesDone, size_t frames) {
  std::fprintf(stderr, "geri: interrupted by %s after %zu of %zu frame%s; no file was left half-written, and --resume "
                       "continues from here\n",
               sig == SIGTERM ? "SIGTERM" : "SIGINT", framesDone, frames, frames == 1 ? "" : "s");
  return 128 + (sig ? sig : SIGINT);
}

int runRender(const RenderArguments& args) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  Scene scene = loadScene(args.scene);
  applyOverrides(args, scene);
  checkFramePatterns(scene);
  for (const std::string& w : scene.warnings) std::fprintf(stderr, "geri: warning: %s\n", w.c_str());
  if (!args.quiet)
    for (const Scene::GeometryStage& g : scene.geometryStages) {
      const std::string in = g.report.pointsIn ? std::to_string(g.report.pointsIn) + " points"
                                               : std::to_string(g.report.facesIn);
      std::fprintf(stderr, "geri: %s: %s: %s -> %zu faces in %.3f s%s%s\n", g.object.c_str(), g.report.op.c_str(),
                   in.c_str(), g.report.facesOut, g.report.seconds, g.report.details.empty() ? "" : "; ",
                   g.report.details.c_str());
    }

  // Legends are drawn before the render, so that a missing font fails before any output.
  std::vector<std::pair<std::string, Image>> legends;
  for (const Material& m : scene.materials) {
    const Visualization& v = m.visualize;
    if (!v.attribute.empty() && !v.legend.empty())
      legends.push_back({v.legend, colourBarImage(v.colormap, v.low, v.high, v.attribute)});
  }

  // Textures are read (and MIP-mapped into the cache) before the render too.
  std::unique_ptr<ImageTextures> textures;
  if (!scene.textures.empty()) textures = std::make_unique<ImageTextures>(scene);

  // The frames to render: all of the range, or with --resume those without a finished file
  // (files are written under a temporary name and renamed, so one that exists is complete).
  const FrameRange& range = scene.render.frames;
  std::vector<int> frames;
  size_t skipped = 0;
  for (int k = range.start; k <= range.end; k += range.step) {
    if (args.resume) {
      removeStaleTemporaries(framePath(scene.render.output, k));
      if (!scene.render.preview.empty()) removeStaleTemporaries(framePath(scene.render.preview, k));
    }
    const bool done = args.resume && std::filesystem::exists(framePath(scene.render.output, k)) &&
                      (scene.render.preview.empty() || std::filesystem::exists(framePath(scene.render.preview, k)));
    if (done) ++skipped;
    else frames.push_back(k);
  }
  if (skipped && !args.quiet)
    std::fprintf(stderr, "geri: --resume: %zu of %d frames are already rendered\n", skipped, range.count());

  ProgressReporter progress("render", ProgressReporter::styleFor(args.quiet));
  // From here on the first SIGINT or SIGTERM stops the render between tiles, or after the file
  // being written; completed frames stay, and --resume continues.
  const InterruptGuard interrupt;
  RenderStats stats;
  RenderOptions options;
  options.cancel = &interrupt.requested();
  options.stats = &stats;
  options.textures = textures.get();
  if (args.threads) options.threads = *args.threads;
  size_t framesDone = 0;
  options.progress = [&](size_t done, size_t total) {
    progress.update(framesDone * total + done, frames.size() * total);
  };
  bool legendsWritten = false;
  auto writeLegends = [&](std::vector<std::string>& written) {
    for (const auto& [path, legend] : legends) {
      writeDisplayImage(legend, path);
      written.push_back(path);
      if (!args.quiet) std::fprintf(stderr, "geri: wrote %s\n", path.c_str());
    }
    legendsWritten = true;
  };
  std::unique_ptr<Renderer> renderer;
  if (!frames.empty()) renderer = std::make_unique<Renderer>(scene, options);
  for (const int frame : frames) {
    if (frames.size() > 1 || range.count() > 1)
      progress.setLabel("render frame " + std::to_string(frame) + " (" + std::to_string(framesDone + 1) + " of " +
                        std::to_string(frames.size()) + ")");
    const auto frameStart = Clock::now();
    std::optional<Image> rendered;
    try {
      rendered = renderer->renderFrame(frame);
    } catch (const RenderCancelled&) {
      progress.finish();
      return interrupted(interrupt.signal(), framesDone, frames.size());
    }
    const Image& image = *rendered;
    const std::string output = framePath(scene.render.output, frame);
    if (stats.nonFiniteSamples > 0) {
      const std::string what = std::to_string(stats.nonFiniteSamples) + " sample" +
                               (stats.nonFiniteSamples == 1 ? "" : "s") + " of frame " + std::to_string(frame) +
                               " gave NaN or infinite radiance (the first at pixel " + std::to_string(stats.nonFiniteX) +
                               ", " + std::to_string(stats.nonFiniteY) + ")";
      if (args.strict) throw RuntimeError(what + "; --strict refuses the frame, so " + output + " is not written");
      progress.finish();
      std::fprintf(stderr, "geri: warning: %s; they are left out of their pixels\n", what.c_str());
    }
    const std::string preview = scene.render.preview.empty() ? "" : framePath(scene.render.preview, frame);
    // Each file is written whole or not at all; and if one of the frame's files fails, the ones
    // already written for it go too, so that a frame is either complete or absent. Legends go with
    // the first frame rendered.
    std::vector<std::string> written;
    try {
      writeExr(image, output, scene.render.pixelType);
      written.push_back(output);
      if (!preview.empty()) {
        writePreview(image, preview);
        written.push_back(preview);
      }
      if (!legendsWritten) writeLegends(written);
    } catch (...) {
      for (const std::string& path : written) std::remove(path.c_str());
      throw;
    }
    ++framesDone;
    if (interrupt.requested() && framesDone < frames.size()) {
      progress.finish();
      return interrupted(interrupt.signal(), framesDone, frames.size());
    }
    if (!args.quiet) {
      progress.finish();
      const double seconds = std::chrono::duration<double>(Clock::now() - frameStart).count();
      std::fprintf(stderr, "geri: wrote %s (%dx%d, %d spp) in %s\n", output.c_str(), image.width, image.height,
                   scene.render.spp, formatDuration(seconds).c_str());
      if (!preview.empty()) std::fprintf(stderr, "geri: wrote %s\n", preview.c_str());
    }
  }
  progress.finish();
  if (!legendsWritten) {  // every frame was there already
    std::vector<std::string> written;
    try {
      writeLegends(written);
    } catch (...) {
      for (const std::string& path : written) std::remove(path.c_str());
      throw;
    }
  }
  if (!args.quiet && frames.size() > 1) {
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    std::fprintf(stderr, "geri: %zu frames in %s\n", frames.size(), formatDuration(seconds).c_str());
  }
  return 0;
}

}  // namespace

std::function<int()> addRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArguments>();
  CLI::App* cmd = app.add_subcommand("render", "Render a scene file to an OpenEXR image");
  cmd->add_option("scene", args->scene, "Scene file (JSON, see docs/scene-format.md)")->required();
  cmd->add_option("-o,--output", args->output, "Output EXR (default: the scene's render.output)");
  cmd->add_option("--preview", args->preview, "Also write a tone-mapped sRGB preview (e.g. out.png)");
  cmd->add_option("--spp", args->spp, "Samples per pixel")->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--threads", args->threads, "Worker threads (default: all cores)")->check(CLI::Range(1, 1024));
  cmd->add_option("--resolution", args->resolution, "Image size as WIDTHxHEIGHT");
  cmd->add_option("--seed", args->seed, "Sampling seed");
  cmd->add_option("--pixel-type", args->pixelType, "EXR pixel type for colour channels")
      ->check(CLI::IsMember({"half", "float"}));
  cmd->add_option("--frame", args->frame, "Render this frame only")->check(CLI::Range(0, 9999999));
  cmd->add_option("--frames", args->frames, "Render the frames FIRST-LAST (inclusive)")->excludes("--frame");
  cmd->add_option("--frame-step", args->frameStep, "Render every Nth frame of the range")->check(CLI::Range(1, 9999999));
  cmd->add_flag("--resume", args->resume, "Skip frames whose output already exists");
  cmd->add_flag("--strict", args->strict, "Fail on NaN or infinite sample values instead of leaving them out");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress or summary output");
  return [args] { return runRender(*args); };
}

}  // namespace geri::cli
