// Reading displacement textures through imageio's image reader: the one place the scene loader
// touches image files.
#include "height_field.h"

#include "geri/core/error.h"
#include "geri/imageio/image_reader.h"

namespace geri::detail {

std::shared_ptr<const HeightField> readHeightField(const std::string& path, const SourceLocation& where) {
  ImageFileReader input(path);
  if (!input.opened())
    throw InputError(where, "cannot read displacement texture \"" + path + "\": " + input.error());
  if (input.width() <= 0 || input.height() <= 0 || input.channelCount() <= 0 || input.depth() > 1)
    throw InputError(where, "displacement texture \"" + path + "\" is not a 2D image");
  std::vector<float> pixels;
  if (!input.readPixels(pixels))
    throw InputError(where, "cannot read displacement texture \"" + path + "\": " + input.error());
  auto field = std::make_shared<HeightField>();
  field->width = input.width();
  field->height = input.height();
  field->values.resize(size_t(input.width()) * size_t(input.height()));
  // The first channel, as data: heights are not colours, so no sRGB decoding.
  const size_t channels = size_t(input.channelCount());
  for (size_t i = 0; i < field->values.size(); ++i) field->values[i] = pixels[i * channels];
  return field;
}

}  // namespace geri::detail
