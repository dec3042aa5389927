#include "background_job.h"
#include "commands.h"
#include "interrupt.h"
#include "progress.h"
#include "render_options.h"

#include "geri/core/error.h"
#include "geri/imageio/image_io.h"
#include "geri/imageio/textures.h"
#include "geri/renderer/camera.h"
#include "geri/renderer/cryptomatte.h"
#include "geri/renderer/render.h"
#include "geri/scene/frame.h"
#include "geri/scene/load_scene.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>


namespace geri::cli {

namespace {

// What the frame's EXR header records of how it was made; the camera at the frame's time (the
// shutter's opening under motion blur).
ExrFrameHeader frameHeader(const Scene& scene, int frame, double renderSeconds, const std::string& sceneHash) {
  const RenderSettings& rs = scene.render;
  ExrFrameHeader h;
  h.frameSeconds = frameTime(rs, frame) + double(rs.shutterOpen) / rs.fps;
  const PerspectiveCamera camera(cameraAt(scene, h.frameSeconds), rs.width, rs.height);
  h.hasCamera = true;
  h.worldToCamera = camera.worldToCamera();
  h.worldToNdc = camera.worldToNdc();
  h.renderSeconds = renderSeconds;
  h.samplesPerPixel = rs.spp;
  h.seed = rs.seed;
  h.frame = frame;
  h.sceneHash = sceneHash;
  h.stringAttributes = cryptomatteHeaderAttributes(scene);  // the scene's alone: the same every frame
  return h;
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
  SceneOptions sceneOptions;
  sceneOptions.geometryCache = geometryCacheFolder(args);
  sceneOptions.overrideRender = [&](RenderSettings& r) { applyOverrides(args, r); };
  Scene scene = loadScene(args.scene, sceneOptions);
  checkFramePatterns(scene.render, scene.file);
  printLoadReport(scene, args.quiet);

  // A preview's writer is loaded before the render, so that a broken installation fails before
  // any work; legends are drawn before it too, so that a missing font fails before any output.
  if (!scene.render.preview.empty()) loadImageModule();
  std::vector<std::pair<std::string, Image>> legends;
  for (const Material& m : scene.materials) {
    const Visualization& v = m.visualize;
    if (!v.attribute.empty() && !v.legend.empty())
      legends.push_back({v.legend, colourBarImage(v.colormap, v.low, v.high, v.attribute)});
  }

  // Textures are read (and MIP-mapped into the cache) before the render too.
  std::unique_ptr<ImageTextures> textures;
  if (!scene.textures.empty()) textures = std::make_unique<ImageTextures>(scene.textures);

  // The frames to render: all of the range, or with --resume those without a finished file
  // (files are written under a temporary name and renamed, so one that exists is complete) and,
  // with --rerender-stale, those whose header says they were made from another scene or build.
  const std::string sceneHash = frameSceneHash(scene);
  const FrameRange& range = scene.render.frames;
  std::vector<int> frames, stale;
  size_t skipped = 0;
  for (const int k : framesOf(range)) {
    if (args.resume) {
      removeStaleTemporaries(framePath(scene.render.output, k));
      if (!scene.render.preview.empty()) removeStaleTemporaries(framePath(scene.render.preview, k));
    }
    const bool done = args.resume && frameComplete(scene.render, k);
    const bool isStale = done && exrSceneHash(framePath(scene.render.output, k)) != sceneHash;
    if (isStale) stale.push_back(k);
    if (done && !(isStale && args.rerenderStale)) ++skipped;
    else frames.push_back(k);
  }
  if (skipped && !args.quiet)
    std::fprintf(stderr, "geri: --resume: %zu of %d frames are already rendered\n", skipped, range.count());
  if (!stale.empty())
    std::fprintf(stderr,
                 args.rerenderStale
                     ? "geri: --resume: frames %s were rendered from another scene or build (geri:sceneHash differs): "
                       "rendering them again\n"
                     : "geri: warning: --resume: frames %s were rendered from another scene or build (geri:sceneHash "
                       "differs); kept: --rerender-stale renders them again\n",
                 compactRanges(stale).c_str());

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
  // The frame being written (on `writer`, while the next renders) and what its report says.
  struct WrittenFrame {
    std::string output, preview;
    int width = 0, height = 0;
    double renderSeconds = 0, writeSeconds = 0;
    bool legends = false;
  };
  BackgroundJob writer;
  std::optional<WrittenFrame> writing;
  size_t framesRendered = 0;
  double bvhSeconds = 0, traceSeconds = 0, writeSeconds = 0;
  bool legendsWritten = false;
  // Each file is written whole or not at all; and if one of the frame's files fails, the ones
  // already written for it go too, so that a frame is either complete or absent. Legends go with
  // the first frame rendered.
  auto writeFiles = [&](const Image& image, const ExrFrameHeader& header, WrittenFrame& frame) {
    const auto writeStart = Clock::now();
    std::vector<std::string> written;
    try {
      if (!frame.output.empty()) {
        writeExr(image, frame.output, scene.render.pixelType, header, softwareName());
        written.push_back(frame.output);
      }
      if (!frame.preview.empty()) {
        writePreview(image, frame.preview);
        written.push_back(frame.preview);
      }
      if (frame.legends)
        for (const auto& [path, legend] : legends) {
          writeDisplayImage(legend, path);
          written.push_back(path);
        }
    } catch (...) {
      for (const std::string& path : written) std::remove(path.c_str());
      throw;
    }
    frame.writeSeconds = std::chrono::duration<double>(Clock::now() - writeStart).count();
  };
  // Waits for the frame being written and reports it.
  auto finishWriting = [&] {
    writer.wait();
    if (!writing) return;
    if (!writing->output.empty()) ++framesDone;
    writeSeconds += writing->writeSeconds;
    if (!args.quiet) {
      progress.finish();
      if (!writing->output.empty())
        std::fprintf(stderr, "geri: wrote %s (%dx%d, %d spp) in %s\n", writing->output.c_str(), writing->width,
                     writing->height, scene.render.spp,
                     formatDuration(writing->renderSeconds + writing->writeSeconds).c_str());
      if (!writing->preview.empty()) std::fprintf(stderr, "geri: wrote %s\n", writing->preview.c_str());
      if (writing->legends)
        for (const auto& legend : legends) std::fprintf(stderr, "geri: wrote %s\n", legend.first.c_str());
    }
    writing.reset();
  };
  const auto renderStart = Clock::now();
  std::unique_ptr<Renderer> renderer;
  if (!frames.empty()) renderer = std::make_unique<Renderer>(scene, options);
  for (const int frame : frames) {
    if (frames.size() > 1 || range.count() > 1)
      progress.setLabel("render frame " + std::to_string(frame) + " (" + std::to_string(framesRendered + 1) + " of " +
                        std::to_string(frames.size()) + ")");
    const auto frameStart = Clock::now();
    std::optional<Image> rendered;
    try {
      rendered = renderer->renderFrame(frame);
    } catch (const RenderCancelled&) {
      finishWriting();
      progress.finish();
      return interrupted(interrupt.signal(), framesDone, frames.size());
    }
    ++framesRendered;
    const double renderSeconds = std::chrono::duration<double>(Clock::now() - frameStart).count();
    bvhSeconds += (framesRendered == 1 ? stats.buildSeconds : 0.0) + stats.updateSeconds;
    traceSeconds += stats.traceSeconds;
    auto header = std::make_shared<const ExrFrameHeader>(frameHeader(scene, frame, renderSeconds, sceneHash));
    WrittenFrame files;
    files.output = framePath(scene.render.output, frame);
    files.preview = scene.render.preview.empty() ? "" : framePath(scene.render.preview, frame);
    files.width = rendered->width;
    files.height = rendered->height;
    files.renderSeconds = renderSeconds;
    files.legends = !legendsWritten && !legends.empty();
    legendsWritten = true;
    if (stats.nonFiniteSamples > 0) {
      const std::string what = std::to_string(stats.nonFiniteSamples) + " sample" +
                               (stats.nonFiniteSamples == 1 ? "" : "s") + " of frame " + std::to_string(frame) +
                               " gave NaN or infinite radiance (the first at pixel " + std::to_string(stats.nonFiniteX) +
                               ", " + std::to_string(stats.nonFiniteY) + ")";
      if (args.strict) {
        finishWriting();
        throw RuntimeError(what + "; --strict refuses the frame, so " + files.output + " is not written");
      }
      progress.finish();
      std::fprintf(stderr, "geri: warning: %s; they are left out of their pixels\n", what.c_str());
    }
    // The frame before is written by now (or its failure ends the render here); this one is
    // written while the next renders, and the last one before the summary.
    finishWriting();
    writing = files;
    auto image = std::make_shared<const Image>(std::move(*rendered));
    writer.start([&writeFiles, &writing, image, header] { writeFiles(*image, *header, *writing); });
    if (interrupt.requested() && framesRendered < frames.size()) {
      finishWriting();
      progress.finish();
      return interrupted(interrupt.signal(), framesDone, frames.size());
    }
  }
  finishWriting();
  progress.finish();
  if (!legendsWritten && !legends.empty()) {  // every frame was there already
    WrittenFrame files;
    files.legends = true;
    writeFiles(Image{}, ExrFrameHeader{}, files);
    writing = files;
    finishWriting();
  }
  if (!args.quiet && frames.size() > 1) {
    const auto now = Clock::now();
    const double seconds = std::chrono::duration<double>(now - start).count();
    const double loading = std::chrono::duration<double>(renderStart - start).count();
    std::fprintf(stderr,
                 "geri: %zu frames in %s: loading %s, BVH %s, tracing and shading %s, writing %s (beside the next "
                 "frame's tracing)\n",
                 frames.size(), formatDuration(seconds).c_str(), formatDuration(loading).c_str(),
                 formatDuration(bvhSeconds).c_str(), formatDuration(traceSeconds).c_str(),
                 formatDuration(writeSeconds).c_str());
  }
  return 0;
}

}  // namespace

std::function<int()> addRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArguments>();
  CLI::App* cmd = app.add_subcommand("render", "Render a scene file to an OpenEXR image");
  cmd->add_option("scene", args->scene, "Scene file (JSON, see docs/scene-format.md)")->required();
  addSceneOverrideOptions(*cmd, *args);
  cmd->add_option("--threads", args->threads, "Worker threads (default: all cores)")->check(CLI::Range(1, 1024));
  cmd->add_option("--frame", args->frame, "Render this frame only")->check(CLI::Range(0, 9999999))->excludes("--frames");
  cmd->add_flag("--resume", args->resume, "Skip frames whose output already exists");
  cmd->add_flag("--rerender-stale", args->rerenderStale,
                "With --resume, render again the frames made from another scene or build (their header's geri:sceneHash)");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress or summary output");
  return [args] { return runRender(*args); };
}

}  // namespace geri::cli
