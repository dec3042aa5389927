#include "geri/imageio/image_reader.h"

#include "oiio_module.h"

namespace geri {

// The file is opened by the OpenImageIO module, which is loaded here when it is not yet.
struct ImageFileReader::State {
  std::unique_ptr<detail::OpenedImageFile> file;
  std::string error;
  std::vector<std::string> noChannels;
};

ImageFileReader::ImageFileReader(const std::string& path) : state_(std::make_unique<State>()) {
  state_->file = detail::oiioModule().openImageFile(path, state_->error);
}

ImageFileReader::~ImageFileReader() = default;

bool ImageFileReader::opened() const { return state_->file != nullptr; }
const std::string& ImageFileReader::error() const { return state_->error; }
int ImageFileReader::width() const { return state_->file ? state_->file->width : 0; }
int ImageFileReader::height() const { return state_->file ? state_->file->height : 0; }
int ImageFileReader::depth() const { return state_->file ? state_->file->depth : 0; }
int ImageFileReader::channelCount() const { return state_->file ? state_->file->channelCount : 0; }
const std::vector<std::string>& ImageFileReader::channelNames() const {
  return state_->file ? state_->file->channelNames : state_->noChannels;
}
int ImageFileReader::originX() const { return state_->file ? state_->file->originX : 0; }
int ImageFileReader::originY() const { return state_->file ? state_->file->originY : 0; }
int ImageFileReader::displayWidth() const { return state_->file ? state_->file->displayWidth : 0; }
int ImageFileReader::displayHeight() const { return state_->file ? state_->file->displayHeight : 0; }
bool ImageFileReader::storesFloat() const { return state_->file && state_->file->storesFloat; }

bool ImageFileReader::readPixels(std::vector<float>& pixels) {
  if (!state_->file) return false;
  return state_->file->readPixels(pixels, state_->error);
}

}  // namespace geri
