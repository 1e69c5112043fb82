/* xdmf.c — the XDMF file beside an output: a temporal collection of
 * grids, every particle a Polyvertex cell (particles/vertex), the fields
 * of each output time as attributes, the HDF5 file named relative to the
 * XDMF's own directory (docs/output-format.md). */
#include "output.h"
#include "output_impl.h"
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <errno.h>
#include <fcntl.h>
#include <rdsph/rdsph.h>

/* XML-escape src into dst (the HDF5 file name may hold & < > " '). */
static void xml_escape(char *dst, size_t len, const char *src)
{
    size_t u = 0;
    for (; *src && u + 7 < len; src++) {
        const char *r = *src == '&'    ? "&amp;"
                        : *src == '<'  ? "&lt;"
                        : *src == '>'  ? "&gt;"
                        : *src == '"'  ? "&quot;"
                        : *src == '\'' ? "&apos;"
                                       : NULL;
        if (r)
            u += (size_t)snprintf(dst + u, len - u, "%s", r);
        else
            dst[u++] = *src;
    }
    dst[u] = 0;
}

static const char xmf_head[] =
    "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    "  <Grid Name=\"rdsph\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
static const char xmf_tail[] = "  </Grid>\n </Domain>\n</Xdmf>\n";

/* The XDMF grid of output k. */
static void xmf_grid(FILE *f, const rdsph_output *o, const rdsph_sim *s, int k)
{
    const char *base = strrchr(o->path, '/');
    base = base ? base + 1 : o->path;
    char h5[2048];
    xml_escape(h5, sizeof h5, base);
    const rdsph_case *c = s->c;
    fprintf(f,
            "   <Grid Name=\"step%06d\" GridType=\"Uniform\">\n"
            "    <Time Value=\"%.17g\"/>\n",
            k, o->times[k]);
    if (o->vertex)
        fprintf(f,
                "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%zu\" "
                "NodesPerElement=\"1\"><DataItem Dimensions=\"%zu 1\" NumberType=\"Int\" "
                "Precision=\"8\" Format=\"HDF\">%s:/particles/vertex</DataItem></Topology>\n",
                o->nint, o->nint, h5);
    else /* an output written before the file had the cells */
        fprintf(f, "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%zu\"/>\n",
                o->nint);
    fprintf(f,
            "    <Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"%zu 3\" "
            "NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/particles/position"
            "</DataItem></Geometry>\n"
            "    <Attribute Name=\"phase\" Center=\"Node\"><DataItem Dimensions=\"%zu\" "
            "NumberType=\"UChar\" Precision=\"1\" Format=\"HDF\">%s:/particles/phase"
            "</DataItem></Attribute>\n",
            o->nint, h5, o->nint, h5);
    for (int e = 0; e < 4 && o->extra[e].name; e++) {
        char nm[256];
        xml_escape(nm, sizeof nm, o->extra[e].name);
        fprintf(f,
                "    <Attribute Name=\"%s\" Center=\"Node\"><DataItem Dimensions=\"%zu\" "
                "NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/steps/%06d/%s"
                "</DataItem></Attribute>\n",
                nm, o->nint, h5, k, nm);
    }
    for (int sp = 0; sp < c->nsp; sp++) {
        const char *kinds[3] = {"C", "G", "m"};
        int has[3] = {c->out_C, 0, 0};
        for (int q = 0; q < c->nif; q++)
            for (int a = 0; s->sc.band[q] && a < rdsph_scene_slots(&s->sc, q); a++)
                if (c->ifc[q].slot_species[a] == sp)
                    has[1] = c->out_G, has[2] = c->out_G;
        for (int t = 0; t < 3; t++)
            if (has[t])
                fprintf(f,
                        "    <Attribute Name=\"%s:%s\" Center=\"Node\"><DataItem "
                        "Dimensions=\"%zu\" NumberType=\"Float\" Precision=\"8\" "
                        "Format=\"HDF\">%s:/steps/%06d/%s/%s</DataItem></Attribute>\n",
                        kinds[t], c->sp[sp].name, o->nint, h5, k, kinds[t], c->sp[sp].name);
    }
    fprintf(f, "   </Grid>\n");
}

/* The XDMF file after output k = o->nsteps - 1.  The first output writes
 * the whole file to a temporary and renames it over any old one; each later
 * output writes its grid and the trailer with one pwrite at the old
 * trailer's offset, so the cost of an output does not grow with the number
 * before it and the file is whole before and after the call.  A failed or
 * short write puts the old trailer back. */
int rdsph_output_xmf(rdsph_output *o, const rdsph_sim *s, rdsph_err *err)
{
    if (!o->root) /* rank 0 writes it */
        return 0;
    const int k = o->nsteps - 1;
    char *text = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&text, &len);
    if (!m)
        return rdsph_err_at(err, RDSPH_EFAIL, o->xmf, 0, 0, "cannot write the XDMF file: %s",
                            strerror(errno));
    const int whole = k == 0 || o->xmf_end <= 0; /* first output, or resumed */
    if (whole)
        fputs(xmf_head, m);
    for (int q = whole ? 0 : k; q <= k; q++)
        xmf_grid(m, o, s, q);
    fputs(xmf_tail, m);
    if (fclose(m)) {
        free(text);
        return rdsph_err_at(err, RDSPH_EFAIL, o->xmf, 0, 0, "cannot write the XDMF file: %s",
                            strerror(errno));
    }
    const long body = (long)(len - strlen(xmf_tail));
    int en = 0;
    if (whole) {
        char tmp[1200];
        snprintf(tmp, sizeof tmp, "%s.tmp", o->xmf);
        FILE *f = fopen(tmp, "w");
        if (!f)
            en = errno ? errno : EIO;
        else {
            const int bad = fwrite(text, 1, len, f) != len;
            if (fclose(f) || bad || rename(tmp, o->xmf)) {
                en = errno ? errno : EIO;
                remove(tmp);
            }
        }
        if (!en)
            o->xmf_end = body;
    } else {
        int fd = open(o->xmf, O_WRONLY);
        if (fd < 0)
            en = errno;
        else {
            const ssize_t w = pwrite(fd, text, len, (off_t)o->xmf_end);
            if (w != (ssize_t)len) {
                en = w < 0 ? errno : ENOSPC;
                /* the file as it was: the old trailer at the old offset */
                if (ftruncate(fd, (off_t)o->xmf_end) == 0)
                    (void)!pwrite(fd, xmf_tail, strlen(xmf_tail), (off_t)o->xmf_end);
            } else
                o->xmf_end += body;
            if (close(fd) && !en)
                en = errno;
        }
    }
    free(text);
    if (en)
        return rdsph_err_at(err, RDSPH_EFAIL, o->xmf, 0, 0, "cannot write the XDMF file: %s",
                            strerror(en));
    return 0;
}
