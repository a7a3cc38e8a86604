#include <penumbra/dump.h>

#include <ImfChannelList.h>
#include <ImfFloatAttribute.h>
#include <ImfFloatVectorAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputPart.h>
#include <ImfIntAttribute.h>
#include <ImfMatrixAttribute.h>
#include <ImfMultiPartInputFile.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>
#include <ImfVecAttribute.h>

#include <cstring>
#include <exception>

namespace penumbra {

namespace {

// An in-memory output stream for OpenEXR.
class StringStream : public Imf::OStream {
public:
    StringStream() : Imf::OStream("memory") {}
    void write(const char c[], int n) override {
        if (pos_ + size_t(n) > bytes_.size()) bytes_.resize(pos_ + size_t(n));
        std::memcpy(bytes_.data() + pos_, c, size_t(n));
        pos_ += size_t(n);
    }
    uint64_t tellp() override { return pos_; }
    void seekp(uint64_t pos) override { pos_ = size_t(pos); }
    std::string take() { return std::move(bytes_); }

private:
    std::string bytes_;
    size_t pos_ = 0;
};

Imf::Header makeHeader(const ExrPart& part, ExrCompression compression, bool multi) {
    Imf::Header h(int(part.width), int(part.height));
    h.compression() = compression == ExrCompression::Zip ? Imf::ZIP_COMPRESSION : Imf::NO_COMPRESSION;
    for (const ExrChannel& c : part.channels) h.channels().insert(c.name, Imf::Channel(Imf::FLOAT));
    if (multi) {
        h.setName(part.name);
        h.setType(Imf::SCANLINEIMAGE);
    }
    for (const auto& [name, value] : part.attributes) {
        if (const auto* s = std::get_if<std::string>(&value)) h.insert(name, Imf::StringAttribute(*s));
        else if (const auto* i = std::get_if<int>(&value)) h.insert(name, Imf::IntAttribute(*i));
        else if (const auto* f = std::get_if<float>(&value)) h.insert(name, Imf::FloatAttribute(*f));
        else if (const auto* m = std::get_if<glm::mat4>(&value)) {
            Imath::M44f e;
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) e[r][c] = (*m)[r][c];
            h.insert(name, Imf::M44fAttribute(e));
        } else if (const auto* v = std::get_if<glm::vec3>(&value)) {
            h.insert(name, Imf::V3fAttribute(Imath::V3f(v->x, v->y, v->z)));
        } else if (const auto* fv = std::get_if<std::vector<float>>(&value)) {
            h.insert(name, Imf::FloatVectorAttribute(*fv));
        }
    }
    return h;
}

Imf::FrameBuffer frameBuffer(const ExrPart& part) {
    Imf::FrameBuffer fb;
    for (const ExrChannel& c : part.channels)
        fb.insert(c.name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(c.pixels.data())),
                                     sizeof(float), sizeof(float) * part.width));
    return fb;
}

}  // namespace

Result<std::string> encodeExr(const std::vector<ExrPart>& parts, ExrCompression compression) {
    if (parts.empty()) return makeError(Errc::InvalidArgument, "encodeExr: no parts");
    for (const ExrPart& p : parts) {
        if (p.width == 0 || p.height == 0) return makeError(Errc::InvalidArgument, "encodeExr: part '" + p.name + "' is empty");
        for (const ExrChannel& c : p.channels)
            if (c.pixels.size() != size_t(p.width) * p.height)
                return makeError(Errc::InvalidArgument, "encodeExr: channel '" + c.name + "' has the wrong pixel count");
    }
    try {
        StringStream stream;
        const bool multi = parts.size() > 1;
        std::vector<Imf::Header> headers;
        for (const ExrPart& p : parts) headers.push_back(makeHeader(p, compression, multi));
        if (!multi) {
            Imf::OutputFile file(stream, headers[0]);
            file.setFrameBuffer(frameBuffer(parts[0]));
            file.writePixels(int(parts[0].height));
        } else {
            Imf::MultiPartOutputFile file(stream, headers.data(), int(headers.size()));
            for (size_t i = 0; i < parts.size(); ++i) {
                Imf::OutputPart out(file, int(i));
                out.setFrameBuffer(frameBuffer(parts[i]));
                out.writePixels(int(parts[i].height));
            }
        }
        return stream.take();
    } catch (const std::exception& e) {
        return makeError(Errc::Io, std::string("OpenEXR encoding failed: ") + e.what());
    }
}

Result<std::vector<ExrPart>> readExr(const std::string& path) {
    try {
        Imf::MultiPartInputFile file(path.c_str());
        std::vector<ExrPart> parts;
        for (int i = 0; i < file.parts(); ++i) {
            const Imf::Header& h = file.header(i);
            ExrPart part;
            if (h.hasName()) part.name = h.name();
            const Imath::Box2i dw = h.dataWindow();
            part.width = uint32_t(dw.max.x - dw.min.x + 1);
            part.height = uint32_t(dw.max.y - dw.min.y + 1);
            for (auto it = h.channels().begin(); it != h.channels().end(); ++it)
                part.channels.push_back({it.name(), std::vector<float>(size_t(part.width) * part.height)});
            Imf::FrameBuffer fb;
            for (ExrChannel& c : part.channels)
                fb.insert(c.name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(c.pixels.data()) -
                                                             (ptrdiff_t(dw.min.x) + ptrdiff_t(dw.min.y) * part.width) * ptrdiff_t(sizeof(float)),
                                             sizeof(float), sizeof(float) * part.width));
            Imf::InputPart in(file, i);
            in.setFrameBuffer(fb);
            in.readPixels(dw.min.y, dw.max.y);
            for (auto it = h.begin(); it != h.end(); ++it) {
                const Imf::Attribute& a = it.attribute();
                if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&a)) part.attributes[it.name()] = s->value();
                else if (const auto* n = dynamic_cast<const Imf::IntAttribute*>(&a)) part.attributes[it.name()] = n->value();
                else if (const auto* f = dynamic_cast<const Imf::FloatAttribute*>(&a)) part.attributes[it.name()] = f->value();
                else if (const auto* m = dynamic_cast<const Imf::M44fAttribute*>(&a)) {
                    glm::mat4 g;
                    for (int r = 0; r < 4; ++r)
                        for (int c = 0; c < 4; ++c) g[r][c] = m->value()[r][c];
                    part.attributes[it.name()] = g;
                } else if (const auto* v = dynamic_cast<const Imf::V3fAttribute*>(&a)) {
                    part.attributes[it.name()] = glm::vec3(v->value().x, v->value().y, v->value().z);
                } else if (const auto* fv = dynamic_cast<const Imf::FloatVectorAttribute*>(&a)) {
                    part.attributes[it.name()] = fv->value();
                }
            }
            parts.push_back(std::move(part));
        }
        return parts;
    } catch (const std::exception& e) {
        return makeError(Errc::Io, path + ": cannot read as OpenEXR: " + e.what());
    }
}

}  // namespace penumbra
