/* c3d.h - reader of C3D motion-capture files (the whole public contract).
 *
 * Implements the format of c3d.org's "The C3D File Format User Guide": the header block,
 * the parameter section (groups and parameters of every type, any number of dimensions,
 * locked flags, descriptions, the next-record offset chain), 3-D point data and analog
 * data, for the Intel, DEC (VAX F-float) and MIPS/SGI (big-endian IEEE) processor types,
 * in integer (POINT:SCALE > 0) and floating-point (POINT:SCALE < 0) storage.  It is the
 * first stage of the ingestion pipeline of ARCHITECTURE.md ("importers/ decode and
 * validate"); it is a leaf module: no SQLite, no printing, no exit.
 *
 * Life cycle: c3d_open_path() or c3d_open_mem() decodes the whole file into memory owned
 * by the returned handle (the input buffer is not kept), every accessor then reads that
 * decoded copy, and c3d_close() frees it.  (With C3D_OPEN_METADATA_ONLY only the header and
 * parameters are kept; with C3D_OPEN_FRAMES_ON_DEMAND everything but the point and analog
 * frames, which c3d_decode_frames() decodes on demand from bytes the caller keeps.)  A handle is immutable after open, so any
 * number of threads may read one handle at the same time; handles are independent.
 *
 * Rules used where a file contradicts itself (each disagreement adds a warning, see
 * c3d_warning_at(); nothing here is an error unless the data cannot be located):
 *   - Processor type: the 4th byte of the parameter section (84 Intel, 85 DEC, 86 MIPS).
 *   - Storage: float when POINT:SCALE < 0; when POINT:SCALE is absent, the header scale
 *     factor decides.  If they disagree on the sign the parameter wins (the header word
 *     is the one vendors forget to update).
 *   - Data start: the header's word 9 (the block that holds the data); POINT:DATA_START is
 *     used only when the header value is 0 or points inside the header/parameter blocks.
 *   - Parameter section: the blocks that its 3rd byte declares, extended up to the header's
 *     data start (writers that undercount the blocks still stop before the data).  The
 *     record chain is followed (the next-record offset read as unsigned 16 bits, since it
 *     only points forward) until a zero name length, a zero offset, the end of that span
 *     or C3D_MAX_RECORDS records; a record cut by the end is dropped with a warning.
 *     When two records share GROUP:NAME, the later one is the one the lookups return
 *     (Vicon files repeat whole groups; ezc3d does the same).  A parameter whose group id
 *     has no group record keeps the group name "".
 *   - Points per frame: POINT:USED when present, else header word 2.
 *   - Analog: ANALOG:USED channels x header word 10 samples per point frame (when word 10
 *     is 0, word 3 / ANALOG:USED when that divides).  When that product differs from
 *     header word 3 (analog values per frame) and word 3 is a multiple of word 10, the
 *     layout whose frames fill the bytes after the data start more closely (without
 *     exceeding them) is used: the header's word 3 / word 10 channels, or the parameters'.
 *     Without ANALOG:USED: word 3 / word 10 channels.
 *   - Frames: POINT:FRAMES when present and not 0 (INT read as unsigned 16 bits, or FLOAT,
 *     which writers use beyond 65,535 frames), else the header range last - first + 1 (with
 *     TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD, two 16-bit words low word first, when
 *     the header's last frame is 0xFFFF or the TRIAL range is wider).  If the chosen count
 *     does not fit in the bytes after the data start, the other source is used when it
 *     fits; if neither fits, the frames that are complete in the file are read and a
 *     warning says how many were dropped (a file cut inside its data is an error only when
 *     no complete frame exists and frames were declared: C3D_E_TRUNCATED).
 *   - First frame: the header's word 4, or TRIAL:ACTUAL_START_FIELD when the TRIAL range
 *     is the one used for the frame count.
 *   - Point rate: POINT:RATE when present and > 0, else the header frame rate (a POINT:RATE
 *     of 0, negative or not finite is a warning, as is a header rate that is none of these
 *     when the parameter is absent).
 *   - Analog rate: ANALOG:RATE when present and > 0, else point rate x samples per frame
 *     (an ANALOG:RATE of 0, negative or not finite is a warning).
 *   - A header analog count (word 3) that differs from the channels x samples used is
 *     always a warning, also when ANALOG:USED settles the layout (e.g. word 3 = 65535).
 *   - Analog channel offsets: ANALOG:OFFSET as stored (signed 16-bit, or unsigned when
 *     ANALOG:FORMAT is "UNSIGNED"), any numeric type accepted; missing entries are 0.
 *     Scales: ANALOG:SCALE (missing entries 1) and ANALOG:GEN_SCALE (missing: 1).
 *   - Point units: POINT:UNITS, default "mm" when absent (the spec's default).
 *
 * Per-sample rules for points (the spec's 4th word): the 4th value, as an integer, holds
 * the camera mask in its high byte and the residual in its low byte, the residual being
 * that byte times |POINT:SCALE|.  Integer files: the signed 16-bit word; negative (the
 * vendor sentinels -1 and -16512 included) marks the sample missing.  Float files: the
 * float converted to an integer; negative or NaN marks it missing, values above 65535
 * (garbage some writers leave) count as 0xFFFF.  A missing sample has residual -1 and
 * camera mask 0.  A sample whose coordinates are not all finite is not valid either.
 * Coordinates are always returned as stored (times the scale in integer files), never
 * replaced by NaN; c3d_point_flags() says what is special about each sample, including
 * the all-zero coordinates that some systems write for gaps.
 */
#ifndef PITCHLAB_C3D_H
#define PITCHLAB_C3D_H

#include <stddef.h>
#include <stdint.h>

#define C3D_WUR __attribute__((warn_unused_result))

typedef struct c3d_file c3d_file;

/* ---- status codes -------------------------------------------------------------------- */
typedef enum c3d_status {
    C3D_OK = 0,
    C3D_E_NOMEM,       /* an allocation failed */
    C3D_E_IO,          /* the path could not be opened or read */
    C3D_E_TRUNCATED,   /* the bytes end before a structure that the file declares */
    C3D_E_MALFORMED,   /* values that contradict the format (bad key, impossible offset) */
    C3D_E_UNSUPPORTED, /* a well-formed feature this reader does not decode (processor) */
    C3D_E_LIMIT,       /* a size beyond one of the named caps below */
    C3D_E_ARG,         /* the caller passed an invalid argument (NULL handle, ...) */
    C3D_E_NOT_FOUND,   /* a lookup found no such group, parameter or label */
    C3D_E_TYPE,        /* a lookup found the parameter but of another type */
    C3D_STATUS_COUNT   /* number of codes; not a code */
} c3d_status;

/* Returns a static, never NULL English message for a c3d_status; unknown codes give a
 * message saying so. */
const char *c3d_strerror(int code);

/* Byte offset value meaning "no position in the file" (e.g. an I/O error). */
#define C3D_NO_OFFSET UINT64_MAX

/* What went wrong and where.  The CLI prints "FILE: offset N: message". */
typedef struct c3d_error {
    int code;           /* a c3d_status */
    uint64_t offset;    /* byte offset in the file where the problem was found, or C3D_NO_OFFSET */
    char message[240];  /* one line, no trailing newline, names what was wrong */
} c3d_error;

/* ---- named caps (a file beyond them gives C3D_E_LIMIT, never an unbounded allocation) -- */
#define C3D_MAX_FILE_BYTES   ((uint64_t)1 << 34) /* 16 GiB: more is not a motion trial */
#define C3D_MAX_WARNINGS     64                  /* further warnings are counted, not kept */
#define C3D_FP_MAX_CHANNELS  16                  /* analog channels per force plate */
#define C3D_MAX_EMPTY_STRINGS 1000000u          /* zero-length CHAR strings per file (no bytes) */
#define C3D_MAX_POINTS       1048576u            /* points per frame (POINT:USED as FLOAT) */
#define C3D_MAX_ANALOG       1048576u            /* analog channels (ANALOG:USED as FLOAT) */
#define C3D_MAX_RECORDS      65536u              /* parameter records kept (the walk ends there) */

/* ---- opening --------------------------------------------------------------------------- */
enum c3d_open_flags {
    C3D_OPEN_METADATA_ONLY = 1u << 0, /* header + parameters only: no point/analog arrays */
    C3D_OPEN_STRICT = 1u << 1,        /* any warning becomes a C3D_E_MALFORMED error */
    C3D_OPEN_FRAMES_ON_DEMAND = 1u << 2 /* as a full open, but point and analog frames are not
                                         * decoded: read them with c3d_decode_frames() */
};

typedef struct c3d_options {
    unsigned flags; /* c3d_open_flags, OR-ed */
} c3d_options;

/* Decodes the file at path.  opt may be NULL (defaults).  On success returns 0 and stores
 * a new handle in *out, which the caller owns and frees with c3d_close().  On failure
 * returns a c3d_status, sets *out to NULL and, when err is not NULL, fills *err.
 * Success does not promise that the header and parameters agree: read the warnings. */
C3D_WUR int c3d_open_path(const char *path, const c3d_options *opt, c3d_file **out,
                          c3d_error *err);

/* As c3d_open_path() over size bytes at data.  The buffer is only read during the call
 * and may be freed right after; size 0 (with any data pointer) gives C3D_E_TRUNCATED. */
C3D_WUR int c3d_open_mem(const void *data, size_t size, const c3d_options *opt,
                         c3d_file **out, c3d_error *err);

/* Frees the handle and everything its accessors returned.  NULL is accepted. */
void c3d_close(c3d_file *f);

/* ---- header and resolved file-wide values --------------------------------------------- */
typedef enum c3d_processor {
    C3D_PROC_INTEL = 84,
    C3D_PROC_DEC = 85,
    C3D_PROC_MIPS = 86
} c3d_processor;

/* The header block's words exactly as stored (decoded in the file's byte order);
 * 16-bit words are unsigned here. */
typedef struct c3d_header {
    unsigned param_block;          /* byte 1: first block of the parameter section */
    unsigned key;                  /* byte 2: 0x50 */
    unsigned n_points;             /* word 2 */
    unsigned analog_per_frame;     /* word 3: analog values per point frame (channels x samples) */
    unsigned first_frame;          /* word 4 (1-based) */
    unsigned last_frame;           /* word 5; 0xFFFF means "see TRIAL" */
    unsigned max_interp_gap;       /* word 6 */
    float scale;                   /* words 7-8: POINT:SCALE copy */
    unsigned data_start;           /* word 9: first block of the data (1-based) */
    unsigned analog_samples;       /* word 10: analog samples per point frame */
    float frame_rate;              /* words 11-12 */
    int has_label_range;           /* word 148 == 0x3039 */
    unsigned label_range_block;    /* word 149 */
    int has_4char_events;          /* word 150 == 0x3039 */
    unsigned n_events;             /* word 151 (at most 18 are stored) */
    unsigned n_param_blocks;       /* parameter section byte 3 */
    unsigned processor_byte;       /* parameter section byte 4 (83 + c3d_processor - 83) */
} c3d_header;

/* File-wide values after the rules at the top of this file were applied. */
typedef struct c3d_info {
    c3d_processor processor;
    int is_float;              /* 1: floating-point storage, 0: 16-bit integers */
    double point_scale;        /* POINT:SCALE (or the header's) as a double */
    size_t n_points;           /* points per frame (markers and model outputs alike) */
    size_t n_frames;           /* point frames decoded */
    uint32_t first_frame;      /* number of the first frame (1-based, as the file counts) */
    double point_rate;         /* Hz */
    size_t n_analog;           /* analog channels */
    size_t analog_samples;     /* analog samples per point frame (0 when there is no analog) */
    double analog_rate;        /* Hz */
    int analog_unsigned;       /* ANALOG:FORMAT is "UNSIGNED" (integer files only) */
    double analog_gen_scale;   /* ANALOG:GEN_SCALE, 1 when absent */
    uint64_t data_offset;      /* byte offset of the first frame */
    uint64_t data_bytes;       /* bytes of point+analog data decoded */
    const char *point_units;   /* POINT:UNITS, "mm" when absent; never NULL */
    double units_to_metres;    /* factor for point_units, 0 when the unit is not known */
} c3d_info;

/* Both return a pointer into the handle (valid until c3d_close); never NULL for a valid handle. */
const c3d_header *c3d_get_header(const c3d_file *f);
const c3d_info *c3d_get_info(const c3d_file *f);

/* Sets *factor to the metres per one unit of a POINT:UNITS string ("mm", "cm", "m", "in",
 * "ft", "um"/"micron", case-insensitive, surrounding blanks ignored); returns 0, or
 * C3D_E_NOT_FOUND (and *factor = 0) for anything else. */
C3D_WUR int c3d_units_to_metres(const char *units, double *factor);

/* ---- points ---------------------------------------------------------------------------- */
/* What a POINT "label" stands for: markers come from POINT:LABELS(2,3,...); the others
 * from the label being listed in POINT:ANGLES, FORCES, MOMENTS, POWERS, SCALARS or
 * REACTIONS (Vicon's convention; the first list that names it wins). */
typedef enum c3d_point_kind {
    C3D_POINT_MARKER = 0,
    C3D_POINT_ANGLE,
    C3D_POINT_FORCE,
    C3D_POINT_MOMENT,
    C3D_POINT_POWER,
    C3D_POINT_SCALAR,
    C3D_POINT_REACTION
} c3d_point_kind;

/* Returns "marker", "angle", "force", "moment", "power", "scalar", "reaction" or "unknown". */
const char *c3d_point_kind_name(c3d_point_kind k);

typedef struct c3d_point {
    const char *label;       /* as stored, trailing blanks removed; "" when the file has none */
    const char *subject;     /* text before the first ':' of label, "" when there is none */
    const char *name;        /* label without the "Subject:" prefix */
    const char *description; /* POINT:DESCRIPTIONS(2,...) entry, "" when absent */
    c3d_point_kind kind;
} c3d_point;

/* Flags of one point sample (c3d_point_flags()). */
enum c3d_sample_flags {
    C3D_SAMPLE_VALID = 1u << 0,        /* 4th value >= 0 and x, y, z all finite */
    C3D_SAMPLE_NEG_RESIDUAL = 1u << 1, /* 4th value negative or NaN: missing */
    C3D_SAMPLE_NAN = 1u << 2,          /* some coordinate is NaN or infinite */
    C3D_SAMPLE_ZERO_XYZ = 1u << 3      /* x = y = z = 0 exactly (a common gap marker) */
};

/* Point descriptions: array of c3d_get_info()->n_points entries (NULL when 0 points). */
const c3d_point *c3d_points(const c3d_file *f);

/* Sets *index to the first point whose full label, or else bare name, equals label
 * (case-sensitive, trailing blanks ignored); returns 0 or C3D_E_NOT_FOUND. */
C3D_WUR int c3d_point_index(const c3d_file *f, const char *label, size_t *index);

/* Per-sample arrays, row-major by frame then point: sample s = frame * n_points + point.
 * All NULL when there are no samples or the file was opened METADATA_ONLY.
 *   xyz:      3 floats per sample, in POINT:UNITS (scaled for integer files)
 *   residual: residual in POINT:UNITS (low byte x |scale|), -1 for missing samples
 *   cameras:  camera mask (high byte of the 4th word), 0 for missing samples
 *   flags:    c3d_sample_flags
 *   fourth:   the stored 4th value (the signed 16-bit word of integer files, the float of
 *             float files), for callers that need what the file holds */
const float *c3d_point_xyz(const c3d_file *f);
const float *c3d_point_residual(const c3d_file *f);
const uint8_t *c3d_point_cameras(const c3d_file *f);
const uint8_t *c3d_point_flags(const c3d_file *f);
const float *c3d_point_fourth(const c3d_file *f);

/* ---- analog ---------------------------------------------------------------------------- */
typedef struct c3d_analog_channel {
    const char *label;       /* ANALOG:LABELS(2,...) entry, trailing blanks removed, "" if absent */
    const char *description; /* ANALOG:DESCRIPTIONS(2,...), "" if absent */
    const char *units;       /* ANALOG:UNITS(2,...), "" if absent */
    double scale;            /* ANALOG:SCALE entry (1 when absent) */
    double offset;           /* ANALOG:OFFSET entry (0 when absent), signedness per FORMAT */
} c3d_analog_channel;

/* Channel descriptions: c3d_get_info()->n_analog entries (NULL when 0). */
const c3d_analog_channel *c3d_analog_channels(const c3d_file *f);

/* Number of analog samples per channel: n_frames x analog_samples. */
size_t c3d_analog_sample_count(const c3d_file *f);

/* Analog arrays, row-major by sample then channel: value (k, c) = a[k * n_analog + c],
 * sample k belonging to point frame k / analog_samples.  raw is the stored value (the
 * 16-bit integer, signed or unsigned per ANALOG:FORMAT, or the float); scaled is
 * (raw - offset) x scale x gen_scale per the spec.  NULL when empty or METADATA_ONLY. */
const float *c3d_analog_raw(const c3d_file *f);
const float *c3d_analog_scaled(const c3d_file *f);

/* ---- decoding frames on demand --------------------------------------------------------- */
/* For callers that keep the file's bytes (a read-only mapping) and want memory bounded by
 * their own buffers rather than by the whole decoded trial: open with
 * C3D_OPEN_FRAMES_ON_DEMAND (or C3D_OPEN_METADATA_ONLY, which leaves out the rotations too),
 * then decode any range of frames from the same bytes, in the
 * layouts of the accessors above restricted to the range (sample s = (frame - first) x
 * n_points + point; analog value (k, c) at k x n_analog + c, k counting from the range's
 * first sample).  Each array must hold count frames' worth; the point arrays are required
 * when the file has points, the analog ones when it has analog samples.  The values are
 * exactly those a full open returns. */
typedef struct c3d_frames_out {
    float *xyz;              /* count x n_points x 3 */
    float *residual;         /* count x n_points */
    uint8_t *cameras;        /* count x n_points */
    uint8_t *flags;          /* count x n_points */
    float *fourth;           /* count x n_points */
    float *analog_raw;       /* count x analog_samples x n_analog */
    float *analog_scaled;    /* count x analog_samples x n_analog */
} c3d_frames_out;

/* Decodes frames [first, first + count) of f from data (size bytes: the bytes f was opened
 * from; they must still hold every frame of f).  Returns 0, C3D_E_ARG (range beyond
 * n_frames, bytes too short, a required array NULL) or C3D_E_NOMEM.  The handle is only
 * read, so threads may decode ranges of one handle at once. */
C3D_WUR int c3d_decode_frames(const c3d_file *f, const void *data, size_t size, size_t first,
                              size_t count, const c3d_frames_out *out);

/* ---- reading from a byte source ------------------------------------------------------- */
/* For callers that must not hold (or map) the whole file: the reader asks a source for the
 * bytes it needs.  c3d_open_source() reads the header, the parameter section and the
 * rotation data, and opens as C3D_OPEN_FRAMES_ON_DEMAND does whatever opt says about that
 * flag (C3D_OPEN_METADATA_ONLY and C3D_OPEN_STRICT keep their meaning); c3d_read_frames()
 * then reads and decodes a range of frames.  A source that holds fewer bytes than its size
 * said (a file truncated by another process meanwhile) gives an error, never a fault.  The
 * handle is only read, so threads may read ranges of one handle at once when the source's
 * read allows it (the file source's does). */
typedef struct c3d_source {
    /* Reads exactly n bytes at offset into buf: returns 0, or a c3d_status with *err filled
     * (C3D_E_IO when the bytes cannot be read, including a source that now ends before
     * offset + n although its size said otherwise). */
    int (*read)(void *ctx, uint64_t offset, void *buf, size_t n, c3d_error *err);
    void *ctx;
    uint64_t size; /* bytes the source holds (the file's size when it was opened) */
} c3d_source;

/* The source of an open file: reads with pread() (so one descriptor serves several threads);
 * errors name path and byte offset, and a file found shorter than it was at init (another
 * process truncated it) is C3D_E_IO, "PATH ends at byte N ... shortened while it was read".  fd and path must outlive the source, which owns
 * neither. */
typedef struct c3d_file_source {
    c3d_source src;
    int fd;
    const char *path;
} c3d_file_source;

/* Fills *s for the open descriptor fd of path: its size from fstat().  Returns 0, C3D_E_IO
 * (fstat failed, or not a regular file) or C3D_E_LIMIT (beyond C3D_MAX_FILE_BYTES), with
 * *err filled. */
C3D_WUR int c3d_file_source_init(c3d_file_source *s, int fd, const char *path, c3d_error *err);

/* As c3d_open_mem() over the bytes of src (see above for the flags). */
C3D_WUR int c3d_open_source(const c3d_source *src, const c3d_options *opt, c3d_file **out,
                            c3d_error *err);

/* Reads frames [first, first + count) of f from src (the source f was opened from) and
 * decodes them into out as c3d_decode_frames() does.  Returns 0, C3D_E_ARG, C3D_E_NOMEM, or
 * the source's error with *err filled (offset: where the read failed). */
C3D_WUR int c3d_read_frames(const c3d_file *f, const c3d_source *src, size_t first, size_t count,
                            const c3d_frames_out *out, c3d_error *err);

/* ---- events ---------------------------------------------------------------------------- */
typedef enum c3d_event_source {
    C3D_EVENT_HEADER = 1, /* the header's event block */
    C3D_EVENT_GROUP = 2   /* the EVENT parameter group (LABELS, CONTEXTS, TIMES, USED), or
                           * EVENTS when there is no EVENT:LABELS (BKIN Dexterit-E) */
} c3d_event_source;

typedef struct c3d_event {
    const char *label;       /* trailing blanks removed */
    const char *context;     /* EVENT:CONTEXTS entry ("" for header events) */
    const char *description; /* EVENT:DESCRIPTIONS entry, "" if absent */
    const char *subject;     /* EVENT:SUBJECTS entry, "" if absent */
    double time;             /* seconds from the start of the capture (EVENT:TIMES is
                              * minutes, seconds: time = 60 * minutes + seconds) */
    int display;             /* header display flag (1 = shown), EVENT:ICON_IDS for groups */
    c3d_event_source source;
} c3d_event;

/* Events from both sources, header ones first, each in file order.  *n receives the count. */
const c3d_event *c3d_events(const c3d_file *f, size_t *n);

/* ---- force plates ------------------------------------------------------------------------ */
typedef struct c3d_force_plate {
    int type;                     /* FORCE_PLATFORM:TYPE (1-4 standard; others passed on) */
    size_t n_channels;            /* channels used: 6 for types 1, 2, 4; 8 for type 3 */
    int channel[C3D_FP_MAX_CHANNELS]; /* 1-based analog channel numbers (CHANNEL column) */
    double corners[4][3];         /* CORNERS, lab frame, point units */
    double origin[3];             /* ORIGIN, plate frame (from the plate centre to the sensor) */
    int has_cal_matrix;           /* CAL_MATRIX given for this plate */
    size_t cal_rows, cal_cols;    /* its dimensions (cal_rows * cal_cols <= 16 * 16) */
    double cal_matrix[C3D_FP_MAX_CHANNELS * C3D_FP_MAX_CHANNELS]; /* row-major: out row x in col */
} c3d_force_plate;

/* FORCE_PLATFORM:USED plates (*n), NULL when none. */
const c3d_force_plate *c3d_force_plates(const c3d_file *f, size_t *n);

/* ---- rotations (6-DOF segment poses: the ROTATION group, markerless systems) -------------- */
/* The C3D rotation data type (written by Theia3D, read by Visual3D and ezc3d): a separate data
 * section starting at block ROTATION:DATA_START, holding for every point frame RATIO
 * subframes (ROTATION:RATIO, else ROTATION:RATE / point rate, else 1), each of USED poses of
 * 17 floats in the file's processor format: a 4x4 homogeneous matrix in column-major order
 * (x axis, y axis, z axis, origin; translation in POINT:UNITS) then a reliability value
 * (negative = no pose at that frame; Theia writes -1 with a NaN matrix).  Labels from
 * ROTATION:LABELS (LABELS2, ... beyond 255).  A ROTATION group with USED > 0 whose DATA_START
 * is missing, 0 or inside the header or parameter blocks is C3D_E_MALFORMED (the data cannot
 * be located); data cut short, or a ROTATION:FRAMES below the point frames, keeps the frames
 * there are, the rest missing, with a warning.  When the frames without a pose would take
 * more bytes than the whole file (a small file declaring many frames of many segments), the
 * poses are left out instead (n_rotations 0, a data-losing warning): nothing the reader
 * allocates grows beyond what the file's size bounds. */
typedef struct c3d_rotation_info {
    size_t n_rotations;      /* ROTATION:USED, 0 when the file has none */
    size_t ratio;            /* subframes per point frame (>= 1 when n_rotations > 0) */
    double rate;             /* Hz: point rate x ratio */
    uint64_t data_offset;    /* byte offset of the rotation data */
} c3d_rotation_info;

#define C3D_ROTATION_FLOATS 17u /* 16 matrix values + reliability */
#define C3D_MAX_ROTATION_RATIO 64u

/* Never NULL for a valid handle. */
const c3d_rotation_info *c3d_rotation_info_of(const c3d_file *f);

/* n_rotations labels (trailing blanks removed, "" when absent), NULL when none. */
const char *const *c3d_rotation_labels(const c3d_file *f);

/* The poses, n_frames x ratio x n_rotations x 17 floats in file order (matrix column-major,
 * then reliability); a missing pose has reliability -1 (its matrix as stored).  NULL when
 * there are none or the file was opened METADATA_ONLY. */
const float *c3d_rotations(const c3d_file *f);

/* ---- parameters (generic) ------------------------------------------------------------------ */
typedef enum c3d_type {
    C3D_TYPE_CHAR = -1,
    C3D_TYPE_BYTE = 1,
    C3D_TYPE_INT = 2,
    C3D_TYPE_FLOAT = 4
} c3d_type;

/* Returns "CHAR", "BYTE", "INT", "FLOAT" or "unknown". */
const char *c3d_type_name(int type);

typedef struct c3d_group {
    int id;                  /* positive group number */
    const char *name;        /* upper-case as stored */
    const char *description;
    int locked;              /* name length was stored negative */
    uint64_t offset;         /* byte offset of its record */
} c3d_group;

typedef struct c3d_param {
    const char *group;       /* name of its group, "" when no group record has its id */
    int group_id;
    const char *name;
    const char *description;
    int locked;
    c3d_type type;
    size_t n_dims;
    const size_t *dims;      /* n_dims entries (NULL when 0: a scalar) */
    size_t n_values;         /* numeric: product of dims (1 for a scalar);
                              * CHAR: strings (product of dims[1..], 1 for 0 or 1 dim) */
    const double *values;    /* numeric types: n_values values, INT signed 16-bit, BYTE
                              * signed 8-bit; NULL for CHAR */
    const char *const *strings; /* CHAR: n_values strings (each dims[0] bytes with trailing
                                 * blanks and NULs removed); NULL for numeric types */
    const uint8_t *raw;      /* the data bytes as stored (before byte-order decoding) */
    size_t raw_size;
    uint64_t offset;         /* byte offset of its record */
} c3d_param;

/* Groups and parameters in file order, duplicates included; index < count. */
size_t c3d_group_count(const c3d_file *f);
const c3d_group *c3d_group_at(const c3d_file *f, size_t i);
size_t c3d_param_count(const c3d_file *f);
const c3d_param *c3d_param_at(const c3d_file *f, size_t i);

/* The parameter named group:name (ASCII case-insensitive; the last record when the file
 * repeats it), or NULL.  Parameters whose group id has no group record have group "". */
const c3d_param *c3d_param_find(const c3d_file *f, const char *group, const char *name);

/* Convenience lookups: value i of a numeric parameter as double / string i of a CHAR one.
 * Return 0, C3D_E_NOT_FOUND (no such parameter or i out of range) or C3D_E_TYPE. */
C3D_WUR int c3d_param_number(const c3d_file *f, const char *group, const char *name,
                             size_t i, double *value);
C3D_WUR int c3d_param_string(const c3d_file *f, const char *group, const char *name,
                             size_t i, const char **value);

/* ---- warnings ---------------------------------------------------------------------------- */
typedef enum c3d_warning_code {
    C3D_W_FRAMES = 1,     /* header and parameters disagree on the frame count, or data short */
    C3D_W_RATE,           /* header and POINT:RATE / ANALOG:RATE disagree, or a rate <= 0 */
    C3D_W_POINTS,         /* header and POINT:USED disagree, or labels missing */
    C3D_W_ANALOG,         /* analog counts disagree */
    C3D_W_DATA_START,     /* header and POINT:DATA_START disagree */
    C3D_W_SCALE,          /* header and POINT:SCALE disagree */
    C3D_W_PARAM,          /* a parameter record was skipped or cut short */
    C3D_W_EVENTS,         /* event block or EVENT group inconsistent */
    C3D_W_FORCE_PLATE     /* FORCE_PLATFORM group inconsistent */
} c3d_warning_code;

/* Each warning has one of two severities, so that a caller can refuse a damaged file and
 * accept one that merely contradicts itself:
 *   loses_data = 1: something the file declares is not in what the handle returns: frames
 *     cut off by the end of the data (or POINT:FRAMES beyond it), parameter records cut
 *     short or skipped (and with them, e.g., every point label), points without a label,
 *     events or force plates the file counts but does not describe, empty strings beyond
 *     the per-file budget.
 *   loses_data = 0: header and parameters disagree and one of them was chosen by the rules
 *     at the top of this file, or a value was out of range and its default used (POINT:RATE
 *     0 or negative, ANALOG:RATE 0 or negative, a header analog count that matches no
 *     layout); every byte of data the file holds is returned. */
typedef struct c3d_warning {
    int code;             /* c3d_warning_code */
    int loses_data;       /* 1: data the file declares is missing from the handle (above) */
    uint64_t offset;      /* byte offset concerned, or C3D_NO_OFFSET */
    const char *message;  /* one line */
} c3d_warning;

/* Warnings raised while decoding (at most C3D_MAX_WARNINGS kept); *dropped, when not NULL,
 * receives how many more there were. */
size_t c3d_warning_count(const c3d_file *f, size_t *dropped);
const c3d_warning *c3d_warning_at(const c3d_file *f, size_t i);

/* Number of data-losing warnings raised (kept and dropped alike): 0 means every warning,
 * if any, loses nothing. */
size_t c3d_data_losses(const c3d_file *f);

/* A short name for a warning code ("frames", "rate", "points", "analog", "data_start",
 * "scale", "parameters", "events", "force_plate"), "unknown" for other values; static. */
const char *c3d_warning_kind_name(int code);

#endif
