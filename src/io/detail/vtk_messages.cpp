#include "detail/vtk_messages.hpp"

#include <vtkAlgorithm.h>
#include <vtkCommand.h>
#include <vtkExecutive.h>
#include <vtkObject.h>
#include <vtkXMLReader.h>

namespace partrans::io::detail {

namespace {

/// "ERROR: In /path/vtkX.cxx, line 342\nvtkXMLImageDataReader (0x55d0): Error reading ...\n"
/// -> "vtkXMLImageDataReader: Error reading ...".
std::string clean(const char* raw) {
  std::string text = raw ? raw : "";
  if (text.rfind("ERROR: In ", 0) == 0 || text.rfind("Warning: In ", 0) == 0) {
    const auto eol = text.find('\n');
    text = eol == std::string::npos ? std::string() : text.substr(eol + 1);
  }
  text = text.substr(0, text.find('\n'));
  const auto address = text.find(" (0x");
  const auto close = address == std::string::npos ? address : text.find("): ", address);
  if (close != std::string::npos) text = text.substr(0, address) + ": " + text.substr(close + 3);
  const auto last = text.find_last_not_of(" \t\r");
  text.erase(last == std::string::npos ? 0 : last + 1);
  return text;
}

}  // namespace

VtkMessages::VtkMessages() {
  callback_->SetCallback(&VtkMessages::on_event);
  callback_->SetClientData(this);
}

VtkMessages::~VtkMessages() {
  for (auto& [object, tag] : observed_)
    if (object) object->RemoveObserver(tag);
  callback_->SetClientData(nullptr);
}

void VtkMessages::watch(vtkObject* object) {
  if (!object) return;
  observed_.emplace_back(object, object->AddObserver(vtkCommand::ErrorEvent, callback_));
  observed_.emplace_back(object, object->AddObserver(vtkCommand::WarningEvent, callback_));
}

void VtkMessages::watch(vtkAlgorithm* algorithm) {
  watch(static_cast<vtkObject*>(algorithm));
  if (algorithm) watch(static_cast<vtkObject*>(algorithm->GetExecutive()));
}

void VtkMessages::watch(vtkXMLReader* reader) {
  watch(static_cast<vtkAlgorithm*>(reader));
  if (reader) reader->SetParserErrorObserver(callback_);
}

std::string VtkMessages::errors(const std::string& fallback) const {
  if (errors_.empty()) return pipeline_failed_ ? "the VTK pipeline reported a failure" : fallback;
  std::string joined;
  for (const auto& e : errors_) {
    if (joined.find(e) != std::string::npos) continue;  // VTK repeats itself per piece
    if (!joined.empty()) joined += "; ";
    joined += e;
  }
  return joined;
}

void VtkMessages::on_event(vtkObject* caller, unsigned long event, void* self, void* message) {
  auto* messages = static_cast<VtkMessages*>(self);
  if (!messages || event != vtkCommand::ErrorEvent) return;  // warnings: silenced, not errors
  if (vtkExecutive::SafeDownCast(caller)) {
    messages->pipeline_failed_ = true;
    return;
  }
  const std::string text = clean(static_cast<const char*>(message));
  if (!text.empty()) messages->errors_.push_back(text);
}

}  // namespace partrans::io::detail
