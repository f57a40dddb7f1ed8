// Vertex attribute locations and fragment outputs shared by every geometry shader and the
// C++ side (runtime/render/gl_layout.hpp; tests/render compares the two).
#define BERANN_ATTR_POSITION 0
#define BERANN_ATTR_NORMAL 1
#define BERANN_ATTR_FEATURE_ID 2
#define BERANN_ATTR_FEATURE_CLASS 3
#define BERANN_OUT_COLOR 0
#define BERANN_OUT_FEATURE_ID 1
#define BERANN_CLASS_COLORS 16
#define BERANN_STYLE_COLORS 64
#define BERANN_FEATURE_STYLE_WIDTH 2048
// The label pass's glyph quads (label.vert; render/label_pass.cpp).
#define BERANN_TEXT_ATTR_POSITION 0
#define BERANN_TEXT_ATTR_UV 1
#define BERANN_TEXT_ATTR_DEPTH_ALPHA 2
