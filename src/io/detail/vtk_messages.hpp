#pragma once
// Private to partrans_io: the one place where VTK's own error reporting is turned into ours.
// VTK reports errors by printing them (through vtkOutputWindow and vtkLogger) rather than
// by return values; readers even leave GetErrorCode() at 0 on a truncated file. A
// VtkMessages collects what the watched objects report instead of letting it reach stderr.
#include <string>
#include <utility>
#include <vector>

#include <vtkCallbackCommand.h>
#include <vtkNew.h>
#include <vtkWeakPointer.h>

class vtkAlgorithm;
class vtkObject;
class vtkXMLReader;

namespace partrans::io::detail {

/// Collects the error events of the objects it watches, for the lifetime of the VtkMessages.
/// An object with an ErrorEvent observer hands its messages to the observer instead of the
/// output window and vtkLogger, so watched objects print nothing; VTK's global warning
/// display must stay on (vtkErrorMacro drops the message, observers included, when it is
/// off). Warnings of watched objects are dropped. One VtkMessages per read or write, used on
/// one thread. It may go before or after the objects it watches: at its destruction it removes
/// its observers from those still alive.
class VtkMessages {
public:
  VtkMessages();
  ~VtkMessages();
  VtkMessages(const VtkMessages&) = delete;
  VtkMessages& operator=(const VtkMessages&) = delete;

  /// Routes the error and warning events of `object` here.
  void watch(vtkObject* object);
  /// Watches an algorithm and its executive (which reports "returned failure for request").
  void watch(vtkAlgorithm* algorithm);
  /// Watches a reader, its executive and the XML parser it creates when reading.
  void watch(vtkXMLReader* reader);

  bool has_errors() const { return !errors_.empty() || pipeline_failed_; }
  /// The error messages (first line of each, without VTK's "ERROR: In file, line" header and
  /// the object address), joined by "; "; `fallback` when there were none. An executive's
  /// "returned failure for request" (which follows the algorithm's own message) is only
  /// reported when the algorithm said nothing.
  std::string errors(const std::string& fallback) const;

private:
  static void on_event(vtkObject* caller, unsigned long event, void* self, void* message);

  vtkNew<vtkCallbackCommand> callback_;
  std::vector<std::pair<vtkWeakPointer<vtkObject>, unsigned long>> observed_;
  std::vector<std::string> errors_;
  bool pipeline_failed_ = false;
};

}  // namespace partrans::io::detail
