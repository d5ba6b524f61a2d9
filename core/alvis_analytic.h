/* alvis core: closed forms for polygonal Lambertian emitters (Lambert's polygon formula) and
 * the polygon clipping they need. Used as the exact near-field term of a VPL and as the
 * independent expectation in accuracy tests. */
#ifndef ALVIS_ANALYTIC_H
#define ALVIS_ANALYTIC_H

#ifdef __cplusplus
extern "C" {
#endif

/* Maximum vertex count any clip in this module produces or accepts. */
#define ALVIS_POLY_MAX 32

/* G = integral over the planar polygon of cos(theta_x) cos(theta_y) / r^2 dA, for a receiver
 * at x with unit normal nx: the polygon is first clipped to the receiver's upper half-space
 * (n . (p - x) >= 0), then Lambert's formula 1/2 |sum_i Theta_i (nx . Gamma_i)| is evaluated.
 * Irradiance from a uniform emitter of radiance L is L * G (which side of the emitter faces x
 * is the caller's check). Edges: x on a vertex or on the polygon's plane gives a finite value
 * (a vertex at x contributes nothing); n < 3, n > ALVIS_POLY_MAX or non-finite input give 0. */
float alvis_polygon_cosine_integral(const float (*poly)[3], int n, const float x[3],
                                    const float nx[3]);

/* Sutherland-Hodgman: keeps the part of poly with dot(pn, p - p0) >= 0. Writes at most cap
 * vertices to dest and returns the count (0 if nothing is left or the input is invalid). */
int alvis_polygon_clip_plane(const float (*poly)[3], int n, const float p0[3], const float pn[3],
                             float (*dest)[3], int cap);

/* Intersection of two convex polygons lying in one plane with unit normal `normal` (clip may
 * wind either way). Returns the vertex count written to dest (at most cap). */
int alvis_polygon_clip_convex(const float (*subject)[3], int ns, const float (*clip)[3], int nc,
                              const float normal[3], float (*dest)[3], int cap);

/* Area of a planar polygon (any winding). */
float alvis_polygon_area(const float (*poly)[3], int n);

#ifdef __cplusplus
}
#endif
#endif
