/* pdf.h - report.pdf printed from report.html by headless Chromium (Debian package
 * `chromium`), the standard HTML-to-PDF engine of the distribution: the page size, margins
 * and page breaks are the HTML's print stylesheet, so the PDF and a browser's print agree.
 *
 * Chromium runs as a child process with its own scratch profile (removed afterwards) and a
 * time limit; no shell is involved.  A printer (pdf_printer_start) is Chromium started
 * before report.html exists, so that its start-up overlaps the caller's work: it waits on
 * its DevTools pipe (--remote-debugging-pipe: fds 3 and 4, one JSON message per NUL) until
 * pdf_printer_print loads the page and asks for the PDF with the parameters of
 * `chromium --headless --print-to-pdf --no-pdf-header-footer`: the same pages, text, fonts
 * and tags; only the dates and the numbering of the structure tree's element ids differ.
 * When that fails the page is printed the one-shot way (pdf_from_html).  Nothing global. */
#ifndef PITCHLAB_PDF_H
#define PITCHLAB_PDF_H
#include <stddef.h>

enum {
    PDF_OK = 0,
    PDF_ENOTFOUND,   /* no chromium (or chromium-browser) on PATH */
    PDF_EFAILED      /* it ran but wrote no PDF (crash, time limit) */
};

/* Prints html_path to pdf_path: `chromium --headless --print-to-pdf`, in one process first and
 * the default way when that writes no PDF.  On failure why holds one line saying what to do. */
int pdf_from_html(const char *html_path, const char *pdf_path, char *why, size_t n);

typedef struct pdf_printer pdf_printer;

/* Starts Chromium in the background and returns at once; NULL when there is no chromium on
 * PATH or it cannot be started (pdf_printer_print then says why or prints the one-shot
 * way).  The caller owns the printer: pdf_printer_print or pdf_printer_free ends it. */
pdf_printer *pdf_printer_start(void);

/* Prints html_path to pdf_path with the started printer p, or with pdf_from_html when p is
 * NULL or fails (no PDF, an error reply, its pipe closed, the time limit); ends and frees p
 * either way.  Returns a PDF_ code; on failure why holds one line. */
int pdf_printer_print(pdf_printer *p, const char *html_path, const char *pdf_path, char *why, size_t n);

/* Stops the printer's Chromium and removes its profile; NULL is a no-op. */
void pdf_printer_free(pdf_printer *p);

#endif
